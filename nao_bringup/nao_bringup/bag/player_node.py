"""``nao bag play``: the ``rosbag2_player`` node, publishing a bag's raw CDR bytes on schedule.

One publisher per topic, with :func:`~nao_bringup.bag.qos.playback_qos` of the recorded
offers (or the ``--qos-profile-overrides-path`` entry), so ``/tf_static`` is again
transient_local (latched). Messages keep their relative timing divided by ``rate``
(:mod:`nao_bringup.bag.playback`); ``--clock HZ`` also publishes ``rosgraph_msgs/Clock`` on
``/clock`` (ClockQoS: keep_last 1, best effort) following bag time. Before the first message
the player can wait until every topic has a subscriber (``--wait-for-subscribers``) and then
``--delay`` seconds. At the end of the bag (restarted with ``loop``) it waits up to
:data:`ACK_TIMEOUT` for reliable subscribers to acknowledge everything, then returns;
SIGINT/SIGTERM stop it at once.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import rclpy
from builtin_interfaces.msg import Time
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosbags.interfaces import Connection, Qos
from rosgraph_msgs.msg import Clock

from nao_bringup.bag.playback import ClockTicker, PlaybackTimeline, start_time_ns
from nao_bringup.bag.qos import describe_qos, playback_qos
from nao_bringup.bag.reader import iter_messages, open_bag
from nao_bringup.bag.recorder_node import to_rclpy_qos
from nao_bringup.interfaces import InterfaceError, get_message_class
from nao_common.lean_spin_node import until_shutdown

CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
_MAX_SLEEP = 0.05  # s: how late a shutdown is noticed
ACK_TIMEOUT = 2.0  # s at the end for reliable subscribers to acknowledge the last messages


@dataclass
class PlayOptions:
    bag: Path
    rate: float = 1.0
    loop: bool = False
    start_offset: float = 0.0  # s after the first message
    topics: tuple[str, ...] = ()  # empty: all
    clock_hz: float = 0.0  # 0: no /clock
    qos_overrides: dict[str, Qos] = field(default_factory=dict)
    delay: float = 0.0  # s before the first message
    wait_for_subscribers: float = 0.0  # s to wait for a subscriber on every topic (0: no wait)
    remaps: dict[str, str] = field(default_factory=dict)  # bag topic -> topic it is played on


class PlayerNode(Node):
    """Publishers for the played topics (and ``/clock``)."""

    def __init__(self, connections: list[Connection], classes: dict[str, type],
                 options: PlayOptions) -> None:
        super().__init__("rosbag2_player")
        self.options = options
        self.publishers_by_topic: dict[str, Publisher] = {}  # by bag topic
        played_types: dict[str, str] = {}  # played topic -> type
        for connection in connections:
            if connection.topic in self.publishers_by_topic:
                continue
            name = options.remaps.get(connection.topic, connection.topic)
            if played_types.setdefault(name, connection.msgtype) != connection.msgtype:
                raise ValueError(f"--remap: '{name}' would carry both {played_types[name]} and "
                                 f"{connection.msgtype}")
            offers = list(getattr(connection.ext, "offered_qos_profiles", []))
            qos = options.qos_overrides.get(connection.topic) or playback_qos(offers)
            self.publishers_by_topic[connection.topic] = self.create_publisher(
                classes[connection.topic], name, to_rclpy_qos(qos))
            shown = connection.topic if name == connection.topic else \
                f"{connection.topic}' as '{name}"
            self.get_logger().info(
                f"Publishing '{shown}' ({connection.msgtype}) with QoS {describe_qos([qos])}")
        self.clock_publisher = (self.create_publisher(Clock, "/clock", CLOCK_QOS)
                                if options.clock_hz > 0 else None)

    def wait_for_subscribers(self, timeout: float) -> bool:
        """Wait until every topic's publisher has a subscriber; False on timeout/shutdown."""
        deadline = time.monotonic() + timeout
        while rclpy.ok(context=self.context):
            missing = [p.topic_name for p in self.publishers_by_topic.values()
                       if p.get_subscription_count() == 0]
            if not missing:
                time.sleep(0.3)  # discovery is asymmetric: let the readers match us as well
                return True
            if time.monotonic() >= deadline:
                self.get_logger().warning(f"No subscriber yet on {missing}; playing anyway")
                return False
            time.sleep(_MAX_SLEEP)
        return False

    def sleep(self, seconds: float) -> bool:
        """Sleep while rclpy is up; False if it was shut down."""
        deadline = time.monotonic() + seconds
        while rclpy.ok(context=self.context):
            left = deadline - time.monotonic()
            if left <= 0:
                return True
            time.sleep(min(left, _MAX_SLEEP))
        return False

    def wait_for_acks(self, timeout: float) -> None:
        """Give reliable subscribers up to ``timeout`` s in all to acknowledge the last
        messages (one deadline shared by the topics)."""
        deadline = time.monotonic() + timeout
        for publisher in self.publishers_by_topic.values():
            left = deadline - time.monotonic()
            if left <= 0:
                break
            if publisher.qos_profile.reliability == ReliabilityPolicy.RELIABLE:
                publisher.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))

    def publish_clock(self, bag_ns: int) -> None:
        sec, nanosec = divmod(bag_ns, 1_000_000_000)
        self.clock_publisher.publish(Clock(clock=Time(sec=sec, nanosec=nanosec)))

    def wait_until(self, due: float, timeline: PlaybackTimeline,
                   ticker: ClockTicker | None) -> bool:
        """Sleep until monotonic time ``due``, publishing /clock ticks; False on shutdown."""
        while rclpy.ok(context=self.context):
            now = time.monotonic()
            if ticker is not None and ticker.due(now):
                self.publish_clock(timeline.bag_time(now))
                ticker.advance(now)
                continue
            if now >= due:
                return True
            wake = min(due, ticker.next_tick) if ticker is not None else due
            time.sleep(min(max(wake - now, 0.0), _MAX_SLEEP))
        return False


def _play_once(node: PlayerNode, reader, connections: list[Connection]) -> int | None:
    """Play the bag once; the number of messages published, ``None`` if interrupted."""
    options = node.options
    start = start_time_ns(reader.start_time, options.start_offset)
    timeline = PlaybackTimeline(start, time.monotonic(), options.rate)
    ticker = (ClockTicker(options.clock_hz, timeline.wall_start)
              if node.clock_publisher is not None else None)
    count = 0
    for connection, stamp, data in iter_messages(reader, connections=connections, start=start):
        if not node.wait_until(timeline.wall_time(stamp), timeline, ticker):
            return None
        node.publishers_by_topic[connection.topic].publish(bytes(data))
        count += 1
    return count if rclpy.ok(context=node.context) else None


def run_player(options: PlayOptions) -> int:
    """Play the bag (see module docstring); returns the exit code (0, also on SIGINT).

    Raises:
        BagError: unreadable bag. InterfaceError: the type of a topic asked for with
            ``topics`` is not installed (other such topics are skipped with a warning).
        ValueError: a requested topic is not in the bag.
    """
    with open_bag(options.bag) as reader:
        connections = [c for c in reader.connections
                       if not options.topics or c.topic in options.topics]
        if missing := sorted(set(options.topics) - {c.topic for c in reader.connections}):
            raise ValueError(f"topics not in the bag: {', '.join(missing)}")
        if missing := sorted(set(options.remaps) - {c.topic for c in reader.connections}):
            raise ValueError(f"--remap: topics not in the bag: {', '.join(missing)}")
        classes, playable = {}, []
        for c in connections:
            try:
                classes[c.topic] = get_message_class(c.msgtype)
            except InterfaceError as error:
                if options.topics:  # asked for by name: an error
                    raise
                # rosbag2 plays the rest too ("Ignoring a topic ..., reason: ...")
                print(f"[nao bag play] ignoring topic '{c.topic}': {error}", file=sys.stderr,
                      flush=True)
                continue
            playable.append(c)
        connections = playable
        rclpy.init(args=[sys.argv[0] if sys.argv else "nao"])
        node = None
        try:
            with until_shutdown():
                node = PlayerNode(connections, classes, options)
                if options.wait_for_subscribers > 0:
                    node.wait_for_subscribers(options.wait_for_subscribers)
                if node.sleep(options.delay) and connections:
                    # (a loop over a bag with nothing to play would spin: play it once)
                    while _play_once(node, reader, connections) and options.loop:
                        pass
                    if rclpy.ok(context=node.context):
                        node.wait_for_acks(ACK_TIMEOUT)
        finally:
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
    return 0
