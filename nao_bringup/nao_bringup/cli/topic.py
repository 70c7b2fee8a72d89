"""``nao topic``: list, info, type, find, echo, pub, hz, bw (``ros2 topic`` syntax)."""

from __future__ import annotations

import argparse
import collections
import math
import sys
import time
from typing import Any

from nao_bringup.cli import _graph
from nao_bringup.cli._graph import CliSession, cli_error
from nao_bringup.message_yaml import (
    MessageYamlError,
    contains_stamp_keyword,
    get_field,
    message_from_dict,
    message_to_ordereddict,
    parse_yaml,
    to_yaml,
    value_to_plain,
)

DEFAULT_TRUNCATE_LENGTH = 128
"""``topic echo`` cuts strings and arrays longer than this, as ros2 does."""
UNKNOWN_NODE_PREFIX = "_NODE_NAME_UNKNOWN"
"""rmw's placeholder node name of an endpoint whose node is not discovered yet."""
PUB_WAIT_FOR_SUBSCRIBER = 5.0
"""``topic pub --once/--times`` waits this long for a matching subscription [s]."""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("topic", help="inspect and use topics (ros2 topic)")
    verbs = parser.add_subparsers(dest="topic_verb", metavar="VERB")
    verbs.required = True

    p = verbs.add_parser("list", help="list the topics of the graph")
    p.add_argument("-t", "--show-types", action="store_true", help="also print the types")
    p.add_argument("-c", "--count-topics", action="store_true", help="only print the count")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="list published and subscribed topics with endpoint counts")
    p.add_argument("--include-hidden-topics", action="store_true",
                   help="also list hidden topics (a name component starts with '_')")
    _graph.add_spin_time(p)
    p.set_defaults(func=_list)

    p = verbs.add_parser("info", help="type and endpoints of a topic")
    p.add_argument("topic_name")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="also list every endpoint with its node and QoS")
    _graph.add_timeout(p, "for the topic to appear")
    _graph.add_spin_time(p)
    p.set_defaults(func=_info)

    p = verbs.add_parser("type", help="type of a topic")
    p.add_argument("topic_name")
    _graph.add_timeout(p, "for the topic to appear")
    p.set_defaults(func=_type)

    p = verbs.add_parser("find", help="topics of a given type")
    p.add_argument("topic_type")
    p.add_argument("-c", "--count-topics", action="store_true")
    p.add_argument("--include-hidden-topics", action="store_true")
    _graph.add_spin_time(p)
    p.set_defaults(func=_find)

    p = verbs.add_parser("echo", help="print messages of a topic as YAML")
    p.add_argument("topic_name")
    p.add_argument("message_type", nargs="?", default=None,
                   help="type (e.g. std_msgs/msg/String); default: read from the graph")
    p.add_argument("--once", action="store_true", help="print the first message and exit")
    p.add_argument("--field", default=None, help="print only this (dotted) field, e.g. pose.x")
    p.add_argument("--timeout", type=_graph.non_negative_number, default=None,
                   help="seconds to wait for the topic (default 5) and, if given, for the "
                        "first message; error when none arrives")
    p.add_argument("-l", "--truncate-length", type=_graph.non_negative_int,
                   default=DEFAULT_TRUNCATE_LENGTH,
                   help=f"cut longer strings and arrays (default {DEFAULT_TRUNCATE_LENGTH})")
    p.add_argument("-f", "--full-length", action="store_true", help="never cut")
    p.add_argument("--no-arr", action="store_true", help="do not print arrays and sequences")
    p.add_argument("--no-str", action="store_true", help="do not print strings")
    p.add_argument("--flow-style", action="store_true", help="print YAML in flow style")
    p.add_argument("--raw", action="store_true", help="print the serialized bytes")
    _graph.add_qos_arguments(p, "subscribe", None)
    p.set_defaults(func=_echo)

    p = verbs.add_parser("pub", help="publish a message given as YAML")
    p.add_argument("topic_name")
    p.add_argument("message_type", help="type, e.g. std_msgs/msg/String")
    p.add_argument("values", nargs="?", default="{}",
                   help="field values in YAML, e.g. \"{data: hello}\" (default: all defaults);"
                        " 'now' stamps a Time field, 'auto' a Header")
    p.add_argument("-r", "--rate", type=float, default=1.0, help="publishing rate [Hz]")
    p.add_argument("-p", "--print", dest="print_nth", type=int, default=1, metavar="N",
                   help="print every N-th published message (0: never)")
    once = p.add_mutually_exclusive_group()
    once.add_argument("-1", "--once", action="store_true", help="publish one message, exit")
    once.add_argument("-t", "--times", type=int, default=0,
                      help="publish this many messages, then exit (0: until Ctrl-C)")
    p.add_argument("-w", "--wait-matching-subscriptions", type=int, default=None, metavar="N",
                   help="wait for N matching subscriptions before publishing "
                        "(default 1 with --once/--times, else 0)")
    p.add_argument("--max-wait-time-secs", type=_graph.non_negative_number,
                   default=PUB_WAIT_FOR_SUBSCRIBER,
                   help="give up waiting for subscriptions after this long and publish "
                        f"anyway (default {PUB_WAIT_FOR_SUBSCRIBER:g})")
    p.add_argument("--keep-alive", type=_graph.non_negative_number, default=0.1,
                   help="keep the publisher alive this long after the last message [s]")
    _graph.add_qos_arguments(p, "publish", "system_default")
    p.set_defaults(func=_pub)

    p = verbs.add_parser("hz", help="print the publishing rate of a topic")
    p.add_argument("topic_name")
    p.add_argument("message_type", nargs="?", default=None)
    p.add_argument("-w", "--window", type=_graph.positive_int, default=10000,
                   help="number of latest messages the statistics use")
    _add_bounds(p)
    p.set_defaults(func=_hz)

    p = verbs.add_parser("bw", help="print the bandwidth used by a topic")
    p.add_argument("topic_name")
    p.add_argument("message_type", nargs="?", default=None)
    p.add_argument("-w", "--window", type=_graph.positive_int, default=100,
                   help="number of latest messages the statistics use")
    _add_bounds(p)
    p.set_defaults(func=_bw)


def _add_bounds(parser: argparse.ArgumentParser) -> None:
    _graph.add_timeout(parser, "for the topic to appear, then for its first message")
    parser.add_argument("-n", "--count", type=int, default=None, metavar="N",
                        help="exit after N measurements (one report a second; the reports "
                             "without one, before the topic's second message, do not count)")
    parser.add_argument("--duration", type=_graph.positive_number, default=None,
                        help="exit after this many seconds of measuring")


# ---------------------------------------------------------------------------- helpers


def _topic_type(session: CliSession, topic: str, type_name: str | None,
                timeout: float | None) -> Any:
    """Message class for ``topic``: the given type, or the one the graph reports."""
    if type_name:
        return _graph.message_class(type_name)
    types = session.wait_for_topic(topic, _graph.DEFAULT_TIMEOUT if timeout is None else timeout)
    if not types:
        waited = _graph.DEFAULT_TIMEOUT if timeout is None else timeout
        raise cli_error(f"topic '{topic}' does not appear to be published yet "
                        f"(waited {waited:g} s); pass its type to subscribe anyway")
    if len(types) > 1:
        raise cli_error(f"topic '{topic}' has several types ({', '.join(types)}); pass one")
    return _graph.message_class(types[0])


def _visible_topics(session: CliSession, include_hidden: bool) -> dict[str, list[str]]:
    return _graph.visible_names(session.topics(), include_hidden)


def _plural(count: int, word: str) -> str:
    return f"{count} {word}" + ("" if count == 1 else "s")


# ---------------------------------------------------------------------------- list / info


def _list(args: argparse.Namespace) -> int:
    def body(session: CliSession) -> int:
        session.settle_graph(args.spin_time)
        topics = _visible_topics(session, args.include_hidden_topics)
        if args.count_topics:
            print(len(topics))
            return 0
        if args.verbose:
            node = session.node
            for title, count, word in (
                    ("Published topics:", node.count_publishers, "publisher"),
                    ("Subscribed topics:", node.count_subscribers, "subscriber")):
                print(title)
                for name, types in topics.items():
                    n = count(name)
                    if n:
                        print(f" * {name} [{', '.join(types)}] {_plural(n, word)}")
                print()
            return 0
        for name, types in topics.items():
            print(f"{name} [{', '.join(types)}]" if args.show_types else name)
        return 0

    return _graph.run_with_node("topic", body)


def _find(args: argparse.Namespace) -> int:
    wanted = _graph.normalized_type(args.topic_type, "msg")  # fail before waiting for the graph

    def body(session: CliSession) -> int:
        session.settle_graph(args.spin_time)
        visible = _visible_topics(session, args.include_hidden_topics)
        return _graph.print_names_of_type(visible, wanted, args.count_topics)

    return _graph.run_with_node("topic", body)


def _type(args: argparse.Namespace) -> int:
    def body(session: CliSession) -> int:
        topic = session.resolve_topic(args.topic_name)
        return _graph.print_types(session.wait_for_topic(topic, args.timeout), "topic", topic,
                                  args.timeout)

    return _graph.run_with_node("topic", body)


def _endpoint_text(info: Any) -> str:
    kind = getattr(info.endpoint_type, "name", str(info.endpoint_type))
    gid = ".".join(f"{b:02x}" for b in info.endpoint_gid)
    return "\n".join([
        f"Node name: {info.node_name}",
        f"Node namespace: {info.node_namespace}",
        f"Topic type: {info.topic_type}",
        f"Topic type hash: {info.topic_type_hash}",
        f"Endpoint type: {kind}",
        f"GID: {gid}",
        "QoS profile:",
        _graph.describe_qos(info.qos_profile),
    ])


def _info(args: argparse.Namespace) -> int:
    def body(session: CliSession) -> int:
        node = session.node
        topic = session.resolve_topic(args.topic_name)
        types = session.wait_for_topic(topic, args.timeout)
        if not types:
            raise cli_error(f"unknown topic '{topic}' (waited {args.timeout:g} s)")

        def endpoints() -> tuple:
            infos = [*node.get_publishers_info_by_topic(topic),
                     *node.get_subscriptions_info_by_topic(topic)]
            return tuple(sorted((str(i.endpoint_gid), i.node_name) for i in infos))

        def names_known() -> bool:  # endpoints are discovered before their nodes' names
            return not any(name.startswith(UNKNOWN_NODE_PREFIX) for _, name in endpoints())

        # the counts need every peer discovered: at least --spin-time (Fast DDS announces
        # every 3 s; a settle of 0.3-2 s alone reported 0 subscriptions in 3 of 6 runs)
        session.settle_endpoints(endpoints, min_time=args.spin_time,
                                 max_time=max(2.0, args.spin_time + 2.0))
        session.spin_until(names_known, _graph.QUIET_TIME * 5)
        publishers = node.get_publishers_info_by_topic(topic)
        subscriptions = node.get_subscriptions_info_by_topic(topic)
        print(f"Type: {', '.join(session.topics().get(topic, types))}")
        if args.verbose:
            print()
        print(f"Publisher count: {len(publishers)}")
        if args.verbose:
            print()
            for info in publishers:
                print(_endpoint_text(info))
                print()
        print(f"Subscription count: {len(subscriptions)}")
        if args.verbose:
            print()
            for info in subscriptions:
                print(_endpoint_text(info))
                print()
        return 0

    return _graph.run_with_node("topic", body)


# ---------------------------------------------------------------------------- echo


def _echo_text(msg: Any, args: argparse.Namespace) -> str:
    options = {
        "truncate_length": None if args.full_length else args.truncate_length,
        "no_arr": args.no_arr,
        "no_str": args.no_str,
    }
    if args.field:
        try:
            value = value_to_plain(get_field(msg, args.field), **options)
        except MessageYamlError as error:
            raise cli_error(f"invalid --field: {error}") from None
        if not isinstance(value, dict | list):
            return f"{value}\n"
        return to_yaml(value, flow_style=args.flow_style)
    return to_yaml(message_to_ordereddict(msg, **options), flow_style=args.flow_style)


def _echo(args: argparse.Namespace) -> int:
    if args.message_type:  # fail on a bad type before touching DDS
        _graph.message_class(args.message_type)

    def body(session: CliSession) -> int:
        topic = session.resolve_topic(args.topic_name)
        cls = _topic_type(session, topic, args.message_type, args.timeout)
        qos = _graph.qos_from_args(args, session, topic)
        received = 0
        errors: list[Exception] = []

        def callback(msg: Any) -> None:
            nonlocal received
            if args.once and received:
                return
            try:
                text = repr(msg) + "\n" if args.raw else _echo_text(msg, args)
            except Exception as error:  # noqa: BLE001 - reported after the spin
                errors.append(error)
                return
            received += 1
            sys.stdout.write(text + "---\n")
            sys.stdout.flush()

        session.node.create_subscription(cls, topic, callback, qos, raw=args.raw)
        if args.timeout is not None:
            if not session.spin_until(lambda: received > 0 or bool(errors), args.timeout):
                raise cli_error(f"no message received on '{topic}' within {args.timeout:g} s")
        session.spin_until(lambda: bool(errors) or (args.once and received > 0), None)
        if errors:
            raise errors[0]
        return 0

    return _graph.run_with_node("topic", body)


# ---------------------------------------------------------------------------- pub


def _pub(args: argparse.Namespace) -> int:
    if args.rate <= 0 or not math.isfinite(args.rate):
        raise cli_error("--rate must be a positive number of Hz")
    if args.times < 0:
        raise cli_error("--times must be >= 0")
    cls = _graph.message_class(args.message_type)
    try:
        values = parse_yaml(args.values, "VALUES")
        if values is None:
            values = {}
        msg = message_from_dict(cls, values)  # validates everything before DDS starts
    except MessageYamlError as error:
        raise cli_error(f"failed to populate message: {error}") from None
    times = 1 if args.once else args.times
    wait_for = args.wait_matching_subscriptions
    if wait_for is None:
        wait_for = 1 if times else 0
    restamp = contains_stamp_keyword(values)

    def body(session: CliSession) -> int:
        from rclpy.duration import Duration
        from rclpy.qos import ReliabilityPolicy

        node = session.node
        topic = session.resolve_topic(args.topic_name)
        qos = _graph.qos_from_args(args)
        publisher = node.create_publisher(cls, topic, qos)
        if wait_for > 0:
            print(f"Waiting for at least {_plural(wait_for, 'matching subscription')}...")
            session.spin_until(lambda: publisher.get_subscription_count() >= wait_for,
                               args.max_wait_time_secs)
        print("publisher: beginning loop")
        period = 1.0 / args.rate
        count = 0
        next_time = time.monotonic()
        current = msg
        while rclpy_ok():
            if restamp:
                current = message_from_dict(
                    cls, values, now_ns=lambda: node.get_clock().now().nanoseconds)
            publisher.publish(current)
            count += 1
            if args.print_nth and count % args.print_nth == 0:
                print(f"publishing #{count}: {current!r}\n", flush=True)
            if times and count >= times:
                break
            next_time += period
            session.spin_for(max(0.0, next_time - time.monotonic()))
        if qos.reliability == ReliabilityPolicy.RELIABLE:
            publisher.wait_for_all_acked(Duration(seconds=2.0))
        session.spin_for(args.keep_alive)
        return 0

    return _graph.run_with_node("topic", body)


def rclpy_ok() -> bool:
    import rclpy

    return rclpy.ok()


# ---------------------------------------------------------------------------- hz / bw


def _measure(args: argparse.Namespace, on_message: Any, report: Any, name: str) -> int:
    """Run a raw subscription on the topic, calling ``report()`` once a second.

    ``report()`` returns whether it printed a measurement; ``--count`` counts those (a report
    of "no new messages" or "waiting for more messages" does not count), and no message
    within ``--timeout`` of subscribing is an error (a topic can exist, with a publisher, and
    publish nothing)."""
    if args.message_type:
        _graph.message_class(args.message_type)
    if args.count is not None and args.count <= 0:
        raise cli_error("--count must be > 0")

    def body(session: CliSession) -> int:
        from rclpy.qos import qos_profile_sensor_data

        topic = session.resolve_topic(args.topic_name)
        cls = _topic_type(session, topic, args.message_type, args.timeout)
        received = [0]

        def callback(data: bytes) -> None:
            received[0] += 1
            on_message(time.monotonic(), len(data))

        # Best effort + volatile matches every publisher, as ros2 hz/bw do.
        session.node.create_subscription(cls, topic, callback, qos_profile_sensor_data,
                                         raw=True)
        if name == "bw":
            print(f"Subscribed to [{topic}]", flush=True)
        start = time.monotonic()
        reports = 0
        while True:
            session.spin_for(1.0)
            reports += bool(report())
            sys.stdout.flush()
            elapsed = time.monotonic() - start
            if args.count is not None and reports >= args.count:
                break
            if args.duration is not None and elapsed >= args.duration:
                break
            if received[0] == 0 and elapsed >= args.timeout:
                break
        if received[0] == 0:
            raise cli_error(f"no message received on '{topic}' in {elapsed:.0f} s")
        return 0

    return _graph.run_with_node("topic", body)


def _hz(args: argparse.Namespace) -> int:
    times: collections.deque[float] = collections.deque(maxlen=args.window + 1)
    reported = [0]
    total = [0]

    def on_message(stamp: float, _size: int) -> None:
        times.append(stamp)
        total[0] += 1

    def report() -> bool:
        if total[0] == reported[0] or len(times) < 2:
            print("no new messages")
            return False
        reported[0] = total[0]
        intervals = [b - a for a, b in zip(list(times)[:-1], list(times)[1:], strict=True)]
        mean = sum(intervals) / len(intervals)
        std = math.sqrt(sum((d - mean) ** 2 for d in intervals) / len(intervals))
        rate = 1.0 / mean if mean > 0 else float("inf")
        print(f"average rate: {rate:.3f}\n"
              f"\tmin: {min(intervals):.3f}s max: {max(intervals):.3f}s "
              f"std dev: {std:.5f}s window: {len(intervals) + 1}")
        return True

    return _measure(args, on_message, report, "hz")


def _format_bytes(value: float) -> str:
    for unit, scale in (("MB", 1e6), ("KB", 1e3)):
        if value >= scale:
            return f"{value / scale:.2f} {unit}"
    return f"{value:.0f} B"


def _bw(args: argparse.Namespace) -> int:
    samples: collections.deque[tuple[float, int]] = collections.deque(maxlen=args.window)

    def on_message(stamp: float, size: int) -> None:
        samples.append((stamp, size))

    def report() -> bool:
        if len(samples) < 2:
            print("no new messages" if not samples else "waiting for more messages")
            return False
        span = time.monotonic() - samples[0][0]
        sizes = [size for _, size in samples]
        rate = sum(sizes) / span if span > 0 else 0.0
        mean = sum(sizes) / len(sizes)
        print(f"{_format_bytes(rate)}/s from {len(sizes)} messages\n"
              f"\tMessage size mean: {_format_bytes(mean)} min: {_format_bytes(min(sizes))} "
              f"max: {_format_bytes(max(sizes))}")
        return True

    return _measure(args, on_message, report, "bw")
