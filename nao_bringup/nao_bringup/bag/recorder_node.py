"""``nao bag record``: the ``rosbag2_recorder`` node, raw subscriptions into a :class:`BagWriter`.

Every ``poll_period`` (0.5 s) the node lists the graph's topics and subscribes to each newly
selected one (:mod:`nao_bringup.bag.selection`) that has a publisher: ``raw=True`` (the
callback gets the CDR bytes, nothing is deserialized), QoS from
:func:`~nao_bringup.bag.qos.recording_qos` of the publishers' offered profiles (or the
``--qos-profile-overrides-path`` entry), which are stored as the topic's
``offered_qos_profiles``. Messages are stamped with their **reception** time, the wall time
at which DDS received them (``received_timestamp`` of the message info), not the time the
recorder got round to them. With ``--use-sim-time`` that is the sim time of the last ``/clock``
received before the message: the recorder keeps the reception times of the ``/clock``
messages (its own deep subscription; before a message is stamped it takes every ``/clock``
still queued) and looks the message's reception up among them. Stamping with the clock at
processing time, as rclpy's time source would (it keeps only the newest ``/clock``), put
queued messages late after the recorder was starved of CPU (a fresh clone's mission bag: its
first messages 0.22 s late); stamping with the ``/clock`` taken in the same round put them up
to 2.5 s early when ``/clock`` had queued up before the data topics were discovered.
Messages received before the first ``/clock`` are held and stamped with it.
SIGINT, SIGTERM, SIGHUP (a closed terminal) or ``--max-duration`` stop the node and close
the bag (last chunk, summary, ``metadata.yaml``).
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from bisect import bisect_right
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rclpy.signals import SignalHandlerOptions
from rosbags.interfaces import Qos
from rosgraph_msgs.msg import Clock as ClockMsg

from nao_bringup.bag.qos import qos_from_profile, qos_time_ns, recording_qos
from nao_bringup.bag.selection import TopicSelection
from nao_bringup.bag.typedefs import TypeDefinitionError, TypeDefinitions, hash_string
from nao_bringup.bag.writer import DEFAULT_CHUNK_SIZE, DEFAULT_FLUSH_INTERVAL, BagWriter, TopicSpec
from nao_bringup.interfaces import InterfaceError, get_message_class
from nao_common.lean_spin_node import until_shutdown


def to_rclpy_qos(qos: Qos) -> QoSProfile:
    """rclpy profile of a rosbags ``Qos`` (same enum values; 0 durations = system default)."""
    def duration(value) -> Duration:
        return Duration(nanoseconds=qos_time_ns(value))

    return QoSProfile(
        history=HistoryPolicy(qos.history.value),
        depth=max(qos.depth, 1),
        reliability=ReliabilityPolicy(qos.reliability.value),
        durability=DurabilityPolicy(qos.durability.value),
        deadline=duration(qos.deadline),
        lifespan=duration(qos.lifespan),
        liveliness=LivelinessPolicy(qos.liveliness.value),
        liveliness_lease_duration=duration(qos.liveliness_lease_duration),
        avoid_ros_namespace_conventions=qos.avoid_ros_namespace_conventions,
    )


@dataclass
class RecordOptions:
    output: Path
    selection: TopicSelection
    qos_overrides: dict[str, Qos] = field(default_factory=dict)
    use_sim_time: bool = False
    max_duration: float | None = None  # s of wall time, None: until stopped
    chunk_size: int = DEFAULT_CHUNK_SIZE
    flush_interval: float = DEFAULT_FLUSH_INTERVAL
    poll_period: float = 0.5  # s between graph polls


CLOCK_HISTORY = 200_000  # /clock messages kept for the look-up (400 s at 500 Hz)
# /clock reader depth: the data readers keep RECORD_DEPTH messages, which lasts much longer
# for a 50 Hz topic than for a 1 kHz /clock; a /clock dropped while the recorder was starved
# would stamp the data received then with the /clock before the gap (10 s at 1 kHz)
CLOCK_DEPTH = 10_000
NO_CLOCK_WARNING = 5.0  # s of wall time without /clock before --use-sim-time warns


class RecorderNode(Node):
    """Subscribes to the selected topics as they appear and writes what arrives."""

    def __init__(self, writer: BagWriter, options: RecordOptions,
                 types: TypeDefinitions | None = None) -> None:
        super().__init__("rosbag2_recorder", parameter_overrides=[
            Parameter("use_sim_time", value=options.use_sim_time)])
        self.writer = writer
        self.options = options
        self.types = types or TypeDefinitions()
        self.subscriptions_by_topic: dict[str, object] = {}
        self._ignored: set[str] = set()  # topics that cannot be recorded (warned once)
        # Wall-clock timers: with --use-sim-time a sim that waits for its subscribers before
        # the first tick would otherwise never let the recorder discover them (deadlock).
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(options.poll_period, self.discover, clock=steady)
        self.create_timer(max(0.05, min(0.25, options.flush_interval / 4)),
                          self.writer.maybe_flush, clock=steady)
        # the /clock messages taken: reception wall times [ns] (non-decreasing) and sim times
        self._clock_received: list[int] = []
        self._clock_values: list[int] = []
        self._before_clock: list[tuple[str, bytes]] = []  # taken before the first /clock
        self._clock_subscription = None
        if options.use_sim_time:
            self._clock_subscription = self.create_subscription(
                ClockMsg, "/clock", self._on_clock,
                QoSProfile(depth=CLOCK_DEPTH, reliability=ReliabilityPolicy.BEST_EFFORT))
            self._no_clock_timer = self.create_timer(NO_CLOCK_WARNING, self._warn_no_clock,
                                                     clock=steady)
        self.get_logger().info("Listening for topics...")
        self.discover()
        self.get_logger().info("Recording...")

    def discover(self) -> None:
        """Subscribe to every selected topic that has publishers and is not recorded yet."""
        for name, _ in self.get_topic_names_and_types():
            if name in self.subscriptions_by_topic or name in self._ignored:
                continue
            if self.options.selection.selects(name):
                self._subscribe(name)

    def never_published(self) -> list[str]:
        """Named topics that were neither recorded nor refused (no publisher appeared)."""
        return sorted(self.options.selection.topics - set(self.subscriptions_by_topic)
                      - self._ignored)

    def _ignore(self, name: str, reason: str) -> None:
        self._ignored.add(name)
        self.get_logger().warning(f"Not recording topic '{name}': {reason}")

    def _subscribe(self, name: str) -> None:
        infos = self.get_publishers_info_by_topic(name)
        if not infos:
            return  # only subscribers so far: the offered QoS is unknown, retry on next poll
        type_names = sorted({i.topic_type for i in infos})
        if len(type_names) != 1:
            self._ignore(name, f"publishers disagree on its type {type_names}")
            return
        type_name = type_names[0]
        try:
            message_class = get_message_class(type_name)
            definition = self.types.get(type_name)
        except (InterfaceError, TypeDefinitionError) as error:
            self._ignore(name, str(error))
            return
        type_hash = definition.type_hash
        dds_hashes = sorted({hash_string(i.topic_type_hash.version, i.topic_type_hash.value)
                             for i in infos} - {""})
        if dds_hashes and type_hash not in dds_hashes:
            self.get_logger().warning(
                f"Topic '{name}': type hash {dds_hashes[0]} announced over DDS differs from the "
                f"installed definition's {type_hash}; storing the announced one")
            type_hash = dds_hashes[0]
        offers = tuple(qos_from_profile(i.qos_profile) for i in infos)
        qos = self.options.qos_overrides.get(name) or recording_qos(offers)
        self.writer.add_topic(TopicSpec(name, type_name, definition.text, type_hash, offers,
                                        definition.encoding))
        self.subscriptions_by_topic[name] = self.create_subscription(
            message_class, name, partial(self._on_message, name), to_rclpy_qos(qos), raw=True)
        self.get_logger().info(f"Subscribed to topic '{name}'")

    def _on_clock(self, msg: ClockMsg, info: dict) -> None:
        self._keep_clock(msg, info)
        self.flush_before_clock()

    def _keep_clock(self, msg: ClockMsg, info: dict) -> None:
        # as rclpy's time source: the stamps follow /clock, also if it jumps (a /sim/reset
        # skips ahead; a replayed or restarted clock may go back)
        value = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec
        received = max(_received_ns(info), self._clock_received[-1] if self._clock_received
                       else 0)  # non-decreasing, for the look-up (a wall clock step back)
        self._clock_received.append(received)
        self._clock_values.append(value)
        if len(self._clock_received) > 2 * CLOCK_HISTORY:
            del self._clock_received[:-CLOCK_HISTORY], self._clock_values[:-CLOCK_HISTORY]

    def _take_queued_clock(self) -> None:
        """Take the /clock messages still queued (received before now, not yet taken)."""
        handle = self._clock_subscription.handle
        while (taken := handle.take_message(ClockMsg, False)) is not None:
            self._keep_clock(*taken)

    def sim_time_at(self, received_ns: int) -> int | None:
        """Sim time [ns] of the last /clock received at or before wall time ``received_ns``
        (the first /clock for earlier ones); None before any /clock."""
        self._take_queued_clock()
        if not self._clock_values:
            return None
        if self._before_clock:  # the first /clock was queued: the held messages go first
            self.flush_before_clock()
        index = bisect_right(self._clock_received, received_ns) - 1
        return self._clock_values[max(index, 0)]

    def flush_before_clock(self) -> None:
        """Write the messages held until the first /clock, stamped with it (or 0 if none came:
        the recording ends)."""
        # the first /clock: held messages are written as soon as there is one, before the
        # history is ever trimmed
        stamp = self._clock_values[0] if self._clock_values else 0
        for topic, data in self._before_clock:
            self.writer.write(topic, stamp, data)
        self._before_clock.clear()

    def _warn_no_clock(self) -> None:
        self._no_clock_timer.cancel()
        if not self._clock_values:
            self.get_logger().warning(
                f"--use-sim-time: no /clock in {NO_CLOCK_WARNING:g} s; the "
                f"{len(self._before_clock)} messages taken so far (and the next ones) are held "
                "in memory until it comes, and stamped 0 if it never does")

    def _on_message(self, topic: str, data: bytes, info: dict) -> None:
        received = _received_ns(info)
        if not self.options.use_sim_time:
            self.writer.write(topic, received, data)
            return
        stamp = self.sim_time_at(received)
        if stamp is None:
            # no /clock yet: sim time would be 0 and start the bag at 0 (recording a running
            # simulation, its latched topics come first); hold them until it comes
            self._before_clock.append((topic, data))
            return
        self.writer.write(topic, stamp, data)


def _received_ns(info: dict) -> int:
    """DDS reception wall time [ns] of a taken message (now if the middleware gave none)."""
    return info.get("received_timestamp") or time.time_ns()


DRAIN_TIME = 0.2  # s of wall time spent taking what DDS already delivered, after the stop


def run_recorder(options: RecordOptions) -> int:
    """Record until SIGINT/SIGTERM/SIGHUP or ``max_duration``; always leaves a complete bag.

    The recorder handles SIGINT, SIGTERM and SIGHUP (its terminal closed, an ssh session
    dropped) itself (rclpy's handlers are off): they only set a
    flag that the spin loop checks between messages. With rclpy's handlers, the signal's
    ``KeyboardInterrupt`` could land inside a write, leaving a half-written record that the
    closing chunk then sealed with a valid CRC (an unreadable bag that ``bag info`` called
    fine)."""
    types = TypeDefinitions()
    writer = BagWriter(options.output, chunk_size=options.chunk_size,
                       flush_interval=options.flush_interval)
    stop = threading.Event()
    handled = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)  # SIGHUP: a closed terminal
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in handled}
    rclpy.init(args=[sys.argv[0] if sys.argv else "nao"],
               signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        with until_shutdown():
            node = RecorderNode(writer, options, types)
            executor = SingleThreadedExecutor()
            executor.add_node(node)
            deadline = None if options.max_duration is None else \
                time.monotonic() + options.max_duration
            while not stop.is_set() and rclpy.ok() and (
                    deadline is None or time.monotonic() < deadline):
                executor.spin_once(timeout_sec=0.1)
            drain_end = time.monotonic() + DRAIN_TIME
            while rclpy.ok() and time.monotonic() < drain_end:
                executor.spin_once(timeout_sec=0.02)
    finally:
        if node is not None:
            node.flush_before_clock()
        info = writer.close()
        if node is not None:
            for name in node.never_published():
                print(f"Topic '{name}' was named but never had a publisher: nothing of it is "
                      "in the bag", file=sys.stderr)
            node.destroy_node()
        print(f"Recording stopped: {info['message_count']} messages on "
              f"{len(info['topics_with_message_count'])} topics in '{options.output}'",
              file=sys.stderr)
        rclpy.try_shutdown()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return 0
