"""Publisher for the bag tests: four topics of four types, published as exact CDR bytes.

/tf_static (tf2_msgs/TFMessage, transient_local, one message at the start), and, under
/bag_test, foot_pressure (nao_msgs/FootPressure), points (sensor_msgs/PointCloud2, 2-30 KB
each) and joint_states (sensor_msgs/JointState). Each message is serialized with rclpy,
padded with zero bytes to a multiple of 4 and published as bytes
(``Publisher.publish(bytes)``); the bytes are kept so the test can compare bags byte for
byte. The padding is what Fast DDS does on the wire anyway (a 150-byte serialization arrives
as 152 bytes), so the kept bytes are exactly what any subscriber receives.

Sequence (lines on stdout): READY once every topic has ``--subscribers`` subscriptions,
PHASE1_DONE after ``--count`` messages per streamed topic, a pause of ``--pause`` s,
PHASE2_START, the second ``--count`` messages (and more until the file ``--until`` exists),
then the pickle ``--out`` is written
({"topics": {topic: {"type": str, "messages": [bytes, ...]}}, "phase1": {topic: n}}) and DONE
printed;
the node waits up to ``--ack-timeout`` s for every subscriber's acknowledgement (ACKED is
printed), then lingers ``--linger`` s so the subscribers take what they received.
"""

from __future__ import annotations

import argparse
import os
import pickle
import random
import sys
import time

import rclpy
from geometry_msgs.msg import TransformStamped
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState, PointCloud2, PointField

from nao_msgs.msg import FootPressure
from tf2_msgs.msg import TFMessage

STREAM_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
TYPES = {
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/bag_test/foot_pressure": "nao_msgs/msg/FootPressure",
    "/bag_test/points": "sensor_msgs/msg/PointCloud2",
    "/bag_test/joint_states": "sensor_msgs/msg/JointState",
}
STREAMED = ("/bag_test/foot_pressure", "/bag_test/points", "/bag_test/joint_states")


def tf_static() -> TFMessage:
    transforms = []
    for child, z in (("l_sole", -0.33), ("r_sole", -0.33), ("CameraTop", 0.12)):
        t = TransformStamped()
        t.header.frame_id = "base_link"
        t.child_frame_id = child
        t.transform.translation.z = z
        t.transform.rotation.w = 1.0
        transforms.append(t)
    return TFMessage(transforms=transforms)


def sample(topic: str, i: int, rng: random.Random):
    if topic == "/bag_test/foot_pressure":
        m = FootPressure()
        m.header.stamp.sec, m.header.stamp.nanosec = i // 100, (i % 100) * 10_000_000
        m.left = [rng.random() * 10 for _ in range(4)]
        m.right = [rng.random() * 10 for _ in range(4)]
        m.left_total, m.right_total = float(sum(m.left)), float(sum(m.right))
        m.left_contact = i % 2 == 0
        return m
    if topic == "/bag_test/points":
        n = rng.randint(170, 2500)  # 12-byte points: 2-30 KB
        m = PointCloud2(height=1, width=n, point_step=12, row_step=12 * n, is_dense=True)
        m.header.frame_id = "CameraTop"
        m.fields = [PointField(name=c, offset=4 * k, datatype=PointField.FLOAT32, count=1)
                    for k, c in enumerate("xyz")]
        m.data = rng.randbytes(12 * n)
        return m
    m = JointState(name=["HeadYaw", "HeadPitch", "LKneePitch", "RKneePitch"])
    m.position = [rng.uniform(-1, 1) for _ in range(4)]
    m.velocity = [float(i)] * 4
    return m


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", required=True)
    parser.add_argument("--subscribers", type=int, default=1)
    parser.add_argument("--count", type=int, default=175, help="per streamed topic and phase")
    parser.add_argument("--rate", type=float, default=150.0, help="Hz per streamed topic")
    parser.add_argument("--pause", type=float, default=1.5)
    parser.add_argument("--linger", type=float, default=1.0)
    parser.add_argument("--ack-timeout", type=float, default=7.0,
                        help="s to wait for the subscribers' acknowledgements before lingering")
    parser.add_argument("--match-timeout", type=float, default=60.0)
    parser.add_argument("--until", default=None,
                        help="phase 2 goes on past --count until this file exists (at most 20 "
                             "times --count): a test can signal recorders while it streams")
    args = parser.parse_args()

    rclpy.init(args=sys.argv[:1])
    node = Node("bag_test_publisher")
    published: dict[str, list[bytes]] = {t: [] for t in TYPES}
    phase1: dict[str, int] = {}
    try:
        classes = {"/tf_static": TFMessage, STREAMED[0]: FootPressure, STREAMED[1]: PointCloud2,
                   STREAMED[2]: JointState}
        pubs = {t: node.create_publisher(c, t, LATCHED_QOS if t == "/tf_static" else STREAM_QOS)
                for t, c in classes.items()}
        deadline = time.monotonic() + args.match_timeout
        while any(p.get_subscription_count() < args.subscribers for p in pubs.values()):
            if time.monotonic() > deadline:
                print("MATCH_TIMEOUT", {t: p.get_subscription_count() for t, p in pubs.items()},
                      flush=True)
                return 1
            time.sleep(0.05)
        # let the subscribers' side of discovery settle as well: a volatile reader that matches
        # the writer after a sample was sent never gets it (both recorders of one fresh-clone
        # run missed one point cloud with 0.5 s here, on a loaded host)
        time.sleep(1.5)
        print("READY", flush=True)

        def send(topic: str, msg) -> None:
            data = serialize_message(msg)
            data += bytes(-len(data) % 4)
            pubs[topic].publish(data)
            published[topic].append(data)

        send("/tf_static", tf_static())
        rng = random.Random(7)
        period = 1.0 / args.rate
        index = 0
        for phase in (1, 2):
            start = time.monotonic()
            i = 0
            while i < args.count or (phase == 2 and args.until and i < 20 * args.count
                                     and not os.path.exists(args.until)):
                for topic in STREAMED:
                    send(topic, sample(topic, index, rng))
                index += 1
                i += 1
                time.sleep(max(0.0, start + i * period - time.monotonic()))
            if phase == 1:
                phase1 = {t: len(m) for t, m in published.items()}
                print("PHASE1_DONE", flush=True)
                time.sleep(args.pause)
                print("PHASE2_START", flush=True)
        with open(args.out, "wb") as f:
            pickle.dump({"topics": {t: {"type": TYPES[t], "messages": m}
                                    for t, m in published.items()},
                         "phase1": phase1}, f)
        print("DONE", flush=True)
        # Reliable delivery of the last samples: a reader that lost a fragment of the last
        # message learns of it only from the writer's next heartbeat (Fast DDS: every 3 s,
        # WriterTimes.heartbeat_period), so a linger of 2 s could end the process before the
        # repair (both recorders once missed the last point cloud on a loaded machine). Wait for
        # the acknowledgements first, for two heartbeat periods at most: the SIGKILLed recorder
        # never acknowledges, so with it the wait always takes the whole time limit.
        waited = time.monotonic()
        deadline = waited + args.ack_timeout  # one limit for all topics, each one waited on
        acked = [p.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))
                 for p in pubs.values()]
        print(f"ACKED {all(acked)} after {time.monotonic() - waited:.2f} s", flush=True)
        time.sleep(args.linger)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
