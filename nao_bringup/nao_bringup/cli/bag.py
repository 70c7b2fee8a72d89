"""``nao bag record|play|info|reindex``: rosbag2-compatible bags (metadata.yaml v9 + MCAP).

The syntax follows ``ros2 bag``; see docs/bags.md. The bag logic is in
:mod:`nao_bringup.bag`; this module parses arguments and maps errors to one-line
:class:`~nao_bringup.cli.main.CliError`.
"""

from __future__ import annotations

import argparse
import re
import time
from pathlib import Path

from nao_bringup.cli._graph import non_negative_number, positive_number

DEFAULT_CLOCK_HZ = 40.0  # ros2 bag play --clock default


def _error(message: str):
    from nao_bringup.cli.main import CliError

    return CliError(message)


def _overrides(path: str | None) -> dict:
    from nao_bringup.bag.qos import QosError, load_qos_overrides

    if not path:
        return {}
    try:
        return load_qos_overrides(path)
    except QosError as error:
        raise _error(str(error)) from None


# -- record ---------------------------------------------------------------------------------

def _record(args: argparse.Namespace) -> int:
    from nao_bringup.bag.recorder_node import RecordOptions, run_recorder
    from nao_bringup.bag.selection import TopicSelection
    from nao_bringup.bag.writer import BagWriteError

    try:
        selection = TopicSelection.create(
            [*args.topics, *(args.topics_option or [])], all_topics=args.all,
            regex=args.regex, exclude_regex=args.exclude_regex,
            include_hidden=args.include_hidden_topics)
    except re.error as error:
        raise _error(f"invalid regular expression: {error}") from None
    if selection.is_empty:
        raise _error("no topics to record: name topics, or use -a/--all or -e/--regex")
    output = Path(args.output or time.strftime("rosbag2_%Y_%m_%d-%H_%M_%S"))
    if output.exists():
        raise _error(f"output folder '{output}' already exists")
    options = RecordOptions(
        output=output, selection=selection, qos_overrides=_overrides(args.qos_overrides),
        use_sim_time=args.use_sim_time, max_duration=args.max_duration,
        chunk_size=args.max_cache_size, flush_interval=args.flush_interval)
    try:
        return run_recorder(options)
    except (BagWriteError, OSError) as error:
        raise _error(str(error)) from None


def _add_record(subparsers) -> None:
    from nao_bringup.bag.writer import DEFAULT_CHUNK_SIZE, DEFAULT_FLUSH_INTERVAL

    parser = subparsers.add_parser(
        "record", help="record topics into a bag",
        description="Record topics into a rosbag2 bag (MCAP). -a records every topic except "
                    "hidden ones and /rosout, /parameter_events (name those to record them). "
                    "Stop with Ctrl-C (SIGINT) or SIGTERM: the bag is closed properly.")
    parser.add_argument("topics", nargs="*", metavar="TOPIC", help="topics to record")
    parser.add_argument("--topics", dest="topics_option", nargs="+", metavar="TOPIC",
                        help="topics to record (same as the positional form)")
    parser.add_argument("-a", "--all", action="store_true", help="record all topics")
    parser.add_argument("-e", "--regex", help="record topics whose name contains a match "
                        "of REGEX (searched, as rosbag2 does)")
    parser.add_argument("-x", "--exclude-regex", help="do not record topics matching REGEX "
                        "(with -a/-e)")
    parser.add_argument("--include-hidden-topics", action="store_true",
                        help="with -a/-e, also record hidden topics (a name part starting "
                             "with '_')")
    parser.add_argument("-o", "--output", metavar="DIR",
                        help="bag directory to create (default rosbag2_<date>-<time>)")
    parser.add_argument("-s", "--storage", choices=["mcap"], default="mcap",
                        help="storage format (only mcap)")
    parser.add_argument("--qos-profile-overrides-path", dest="qos_overrides", metavar="FILE",
                        help="YAML {topic: {reliability: ..., durability: ..., ...}} "
                             "replacing the subscription QoS of those topics")
    parser.add_argument("--use-sim-time", action="store_true",
                        help="stamp messages with /clock time instead of system time")
    parser.add_argument("--max-duration", type=positive_number, metavar="SEC",
                        help="stop recording after SEC seconds")
    parser.add_argument("--max-cache-size", type=int, default=DEFAULT_CHUNK_SIZE,
                        metavar="BYTES", help="size at which a chunk is written to disk "
                                              f"(default {DEFAULT_CHUNK_SIZE})")
    parser.add_argument("--flush-interval", type=positive_number, default=DEFAULT_FLUSH_INTERVAL,
                        metavar="SEC", help="write a chunk to disk when its first message "
                                            f"is SEC old (default {DEFAULT_FLUSH_INTERVAL}); "
                                            "bounds what a crash loses")
    parser.set_defaults(func=_record)


# -- info -----------------------------------------------------------------------------------

def _info(args: argparse.Namespace) -> int:
    from nao_bringup.bag.info import format_info
    from nao_bringup.bag.reader import BagError, summarize

    try:
        print(format_info(summarize(args.bag_path)), end="")
    except BagError as error:
        raise _error(str(error)) from None
    return 0


def _add_info(subparsers) -> None:
    parser = subparsers.add_parser("info", help="print a summary of a bag",
                                   description="Print a summary of a bag.")
    parser.add_argument("bag_path", help="bag directory (or .mcap file)")
    parser.add_argument("-s", "--storage", choices=["mcap"], default="mcap",
                        help="storage format (only mcap)")
    parser.set_defaults(func=_info)


# -- play -----------------------------------------------------------------------------------

def _play(args: argparse.Namespace) -> int:
    from nao_bringup.bag.player_node import PlayOptions, run_player
    from nao_bringup.bag.reader import BagError
    from nao_bringup.interfaces import InterfaceError

    topics = tuple(t if t.startswith("/") else f"/{t}" for t in args.topics or ())
    options = PlayOptions(
        bag=Path(args.bag_path), rate=args.rate, loop=args.loop, start_offset=args.start_offset,
        topics=topics, clock_hz=args.clock or 0.0, qos_overrides=_overrides(args.qos_overrides),
        delay=args.delay, wait_for_subscribers=args.wait_for_subscribers,
        remaps=dict(args.remap or ()))
    unknown = sorted(set(options.remaps) - set(topics)) if topics else []
    if unknown:
        raise _error(f"--remap names {unknown}, which --topics does not play")
    try:
        return run_player(options)
    except (BagError, InterfaceError, ValueError) as error:
        raise _error(str(error)) from None


def _add_play(subparsers) -> None:
    parser = subparsers.add_parser(
        "play", help="play back a bag",
        description="Publish the messages of a bag with their recorded timing and QoS.")
    parser.add_argument("bag_path", help="bag directory (or .mcap file)")
    parser.add_argument("-s", "--storage", choices=["mcap"], default="mcap",
                        help="storage format (only mcap)")
    parser.add_argument("-r", "--rate", type=positive_number, default=1.0,
                        help="playback speed factor (default 1.0)")
    parser.add_argument("-l", "--loop", action="store_true", help="play the bag repeatedly")
    parser.add_argument("--start-offset", type=non_negative_number, default=0.0, metavar="SEC",
                        help="start SEC seconds after the first message")
    parser.add_argument("--topics", nargs="+", metavar="TOPIC", help="play only these topics")
    parser.add_argument("--clock", type=positive_number, nargs="?", const=DEFAULT_CLOCK_HZ,
                        metavar="HZ", help="publish /clock (bag time) at HZ "
                                           f"(default {DEFAULT_CLOCK_HZ:g})")
    parser.add_argument("--qos-profile-overrides-path", dest="qos_overrides", metavar="FILE",
                        help="YAML {topic: {reliability: ..., durability: ..., ...}} "
                             "replacing the recorded QoS of those topics")
    parser.add_argument("-d", "--delay", type=non_negative_number, default=0.0, metavar="SEC",
                        help="sleep SEC seconds before playing")
    parser.add_argument("--wait-for-subscribers", type=non_negative_number, nargs="?", const=10.0,
                        default=0.0, metavar="TIMEOUT",
                        help="before playing, wait up to TIMEOUT s (default 10) until every "
                             "played topic has a subscriber")
    parser.add_argument("-m", "--remap", nargs="+", type=_remap, metavar="OLD:=NEW",
                        help="play bag topic OLD on topic NEW (as ros2 bag play --remap)")
    parser.set_defaults(func=_play)


def _remap(text: str) -> tuple[str, str]:
    """``OLD:=NEW`` -> (``/OLD``, ``/NEW``): absolute topic names (the player's namespace is
    the root)."""
    from rclpy.exceptions import NameValidationException
    from rclpy.validate_full_topic_name import validate_full_topic_name

    old, sep, new = text.partition(":=")
    if not sep or not old.strip() or not new.strip() or ":=" in new:
        raise argparse.ArgumentTypeError(f"'{text}' is not OLD:=NEW")
    names = tuple(n if n.startswith("/") else f"/{n}" for n in (old.strip(), new.strip()))
    for name in names:
        try:
            validate_full_topic_name(name)
        except NameValidationException as error:
            raise argparse.ArgumentTypeError(
                f"'{text}': '{name}' is not a valid topic name ({str(error).splitlines()[0]})"
            ) from None
    return names


# -- reindex --------------------------------------------------------------------------------

def _reindex(args: argparse.Namespace) -> int:
    from nao_bringup.bag.reader import BagError
    from nao_bringup.bag.recovery import reindex

    try:
        report = reindex(args.bag_path, keep_original=args.keep_original)
    except (BagError, OSError) as error:
        raise _error(str(error)) from None
    for file in report.files:
        if file.complete:
            print(f"{file.path}: complete, {file.message_count} messages")
        else:
            print(f"{file.path}: recovered {file.message_count} messages from {file.chunks} "
                  f"complete chunks ({file.error or 'no footer'})")
            for skipped in file.skipped_chunks:
                print(f"{file.path}: skipped a corrupt {skipped}")
            if file.original_kept:
                print(f"{file.path}: the damaged file is kept as {file.original_kept}")
    print(f"Wrote {report.directory / 'metadata.yaml'}: {report.message_count} messages on "
          f"{len(report.metadata['topics_with_message_count'])} topics")
    return 0


def _add_reindex(subparsers) -> None:
    parser = subparsers.add_parser(
        "reindex", aliases=["recover"], help="repair a bag whose recorder was killed",
        description="Rebuild metadata.yaml and, for MCAP files without summary (recorder "
                    "killed) or with corrupt chunks, rewrite them as complete files keeping "
                    "every readable chunk; a damaged file whose data was dropped is kept as "
                    "<file>.orig.")
    parser.add_argument("bag_path", help="bag directory")
    parser.add_argument("-s", "--storage", choices=["mcap"], default="mcap",
                        help="storage format (only mcap)")
    parser.add_argument("--keep-original", action="store_true",
                        help="keep each rewritten file as <file>.orig (always kept when "
                             "data was dropped)")
    parser.set_defaults(func=_reindex)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "bag", help="record, play and inspect bags",
        description="rosbag2-compatible bags (MCAP) without rosbag2.")
    commands = parser.add_subparsers(dest="bag_command", metavar="COMMAND")
    commands.required = True
    for add in (_add_record, _add_info, _add_play, _add_reindex):
        add(commands)
