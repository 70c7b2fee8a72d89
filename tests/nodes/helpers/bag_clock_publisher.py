"""Sim-time publisher for the bag tests: ``/clock`` and ``/bag_test/stamped`` every tick.

Tick k (k = 1 .. ``--ticks``) publishes ``/clock`` = k x 10 ms (best effort, as a simulator
does) and then a ``std_msgs/Header`` on ``/bag_test/stamped`` whose stamp is that same sim time
(reliable, depth 1000), one tick every 10 ms of wall time. It starts once both topics have
``--subscribers`` subscriptions (prints READY), prints TICK <k> every 50 ticks, and DONE.
``--first-tick`` K0 starts the clock at K0 x 10 ms; ``--latched`` first publishes one Header
on ``/bag_test/latched`` (reliable, transient local), before any ``/clock``; ``--wall-tick``
sets the wall time per tick (a simulation faster than real time).
"""

from __future__ import annotations

import argparse
import time

import rclpy
from builtin_interfaces.msg import Time
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header

TICK = 0.01  # s of sim and of wall time per tick


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--ticks", type=int, default=300)
    parser.add_argument("--subscribers", type=int, default=1)
    parser.add_argument("--first-tick", type=int, default=1)
    parser.add_argument("--latched", action="store_true")
    parser.add_argument("--wall-tick", type=float, default=TICK, help="s of wall time per tick")
    args = parser.parse_args()
    rclpy.init()
    node = Node("bag_clock_publisher")
    try:
        if args.latched:
            latched = node.create_publisher(
                Header, "/bag_test/latched",
                QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
            latched.publish(Header(frame_id="latched"))
        clock = node.create_publisher(Clock, "/clock",
                                      QoSProfile(depth=10,
                                                 reliability=ReliabilityPolicy.BEST_EFFORT))
        stamped = node.create_publisher(Header, "/bag_test/stamped", QoSProfile(depth=1000))
        while min(clock.get_subscription_count(),
                  stamped.get_subscription_count()) < args.subscribers:
            time.sleep(0.05)
        time.sleep(1.5)  # both sides finish matching (/clock is best effort: no repair)
        print("READY", flush=True)
        start = time.monotonic()
        for k in range(args.first_tick, args.first_tick + args.ticks):
            stamp = Time(sec=(k * 10) // 1000, nanosec=((k * 10) % 1000) * 1_000_000)
            clock.publish(Clock(clock=stamp))
            stamped.publish(Header(stamp=stamp, frame_id=str(k)))
            if k % 50 == 0:
                print(f"TICK {k}", flush=True)
            next_tick = start + (k - args.first_tick + 1) * args.wall_tick
            time.sleep(max(0.0, next_tick - time.monotonic()))
        time.sleep(1.0)  # reliable deliveries complete
        print("DONE", flush=True)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
