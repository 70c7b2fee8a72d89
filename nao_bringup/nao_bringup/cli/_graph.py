"""Shared plumbing of the graph verbs (topic, service, node, param).

Each command runs one short-lived, hidden CLI node (its name starts with ``_`` so
``nao node list`` skips it, as ros2cli's daemon-less nodes are skipped) and spins it
until a condition holds or a deadline passes. There is no ros2 daemon: discovery
starts with the command, and Fast DDS can take up to ~3 s to see every peer, so
lookups of a named entity wait for it (and return as soon as it is there), and
listings spin a fixed discovery time (``--spin-time``).

rclpy is imported lazily, so that ``nao --help`` and argument errors stay fast.
"""

from __future__ import annotations

import argparse
import os
import secrets
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

from nao_bringup.interfaces import InterfaceError, get_message_class, get_service_class
from nao_common.cli_args import (  # noqa: F401 (the CLI's argument types)
    non_negative_int,
    non_negative_number,
    positive_int,
    positive_number,
)

DEFAULT_TIMEOUT = 5.0
"""Default wait for a named topic / service / node to be discovered [s]."""
DISCOVERY_TIME = 3.2
"""Listings spin this long before printing the graph [s] (``--spin-time``).

Fast DDS peers answer a new participant's announcement at once only some of the time;
otherwise it learns of them from their periodic announcement, every 3 s by default
(measured here: 0.01 s to 2.7 s). A shorter wait lists only part of the graph.
"""
QUIET_TIME = 0.3
"""A node's endpoints are settled when they did not change for this long [s]."""

QOS_PROFILES = ("system_default", "sensor_data", "services_default", "parameters",
                "parameter_events", "action_status_default", "best_available")
QOS_RELIABILITY = ("system_default", "reliable", "best_effort", "best_available")
QOS_DURABILITY = ("system_default", "transient_local", "volatile", "best_available")
QOS_HISTORY = ("system_default", "keep_last", "keep_all")


def cli_error(message: str) -> Exception:
    """A :class:`nao_bringup.cli.main.CliError` (imported lazily: main imports the verbs)."""
    from nao_bringup.cli.main import CliError

    return CliError(message)


def message_class(type_name: str) -> Any:
    try:
        return get_message_class(type_name)
    except InterfaceError as error:
        raise cli_error(str(error)) from None


def service_class(type_name: str) -> Any:
    try:
        return get_service_class(type_name)
    except InterfaceError as error:
        raise cli_error(str(error)) from None


def unique_node_name(verb: str) -> str:
    """A hidden node name that no other process uses: ``_nao_cli_<verb>_<pid>_<hex>``."""
    return f"_nao_cli_{verb}_{os.getpid()}_{secrets.token_hex(3)}"


def is_hidden_name(name: str) -> bool:
    """True when a component of a ROS name starts with ``_`` (hidden by ros2cli listings)."""
    return any(part.startswith("_") for part in name.split("/") if part)


def split_node_name(full_name: str) -> tuple[str, str]:
    """``(namespace, name)`` of ``/ns/node`` (``node`` alone means namespace ``/``)."""
    full_name = full_name.strip()
    if not full_name.startswith("/"):
        full_name = "/" + full_name
    namespace, _, name = full_name.rpartition("/")
    if not name:
        raise cli_error(f"invalid node name '{full_name}'")
    return namespace or "/", name


def join_node_name(namespace: str, name: str) -> str:
    return f"{namespace.rstrip('/')}/{name}"


class CliSession:
    """A hidden CLI node plus its executor, with helpers to spin until something happens."""

    def __init__(self, node: Any, executor: Any) -> None:
        self.node = node
        self.executor = executor

    # ------------------------------------------------------------------ spinning
    def spin_once(self, timeout: float) -> None:
        self.executor.spin_once(timeout_sec=max(0.0, timeout))

    def spin_until(self, condition: Callable[[], bool], timeout: float | None,
                   period: float = 0.05) -> bool:
        """Spin until ``condition()`` is true (returns True) or ``timeout`` [s] passes (False).

        ``timeout`` None waits forever.
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            if condition():
                return True
            if deadline is None:
                self.spin_once(period)
                continue
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return False
            self.spin_once(min(period, remaining))

    def spin_for(self, seconds: float) -> None:
        self.spin_until(lambda: False, seconds)

    # ------------------------------------------------------------------ names
    def resolve_topic(self, name: str) -> str:
        try:
            return self.node.resolve_topic_name(name)
        except Exception as error:  # rclpy raises several types for invalid names
            raise cli_error(f"invalid topic name '{name}': {error}") from None

    def resolve_service(self, name: str) -> str:
        try:
            return self.node.resolve_service_name(name)
        except Exception as error:
            raise cli_error(f"invalid service name '{name}': {error}") from None

    # ------------------------------------------------------------------ graph
    def own_node_name(self) -> str:
        return self.node.get_fully_qualified_name()

    def node_names(self) -> list[str]:
        """Fully qualified names of the discovered nodes, without this CLI node."""
        own = self.own_node_name()
        names = {join_node_name(ns, name) for name, ns in self.node.get_node_names_and_namespaces()}
        names.discard(own)
        return sorted(names)

    def topics(self) -> dict[str, list[str]]:
        return dict(self.node.get_topic_names_and_types())

    def services(self) -> dict[str, list[str]]:
        return dict(self.node.get_service_names_and_types())

    def settle_graph(self, spin_time: float = DISCOVERY_TIME) -> None:
        """Spin ``spin_time`` [s] so that discovery can find every peer before listing."""
        self.spin_for(spin_time)

    def wait_for_topic(self, topic: str, timeout: float | None) -> list[str]:
        """Types of ``topic`` once it is in the graph; [] if it did not appear in time."""
        found: list[str] = []

        def present() -> bool:
            found[:] = self.topics().get(topic, [])
            return bool(found)

        self.spin_until(present, timeout)
        return list(found)

    def wait_for_service(self, service: str, timeout: float | None) -> list[str]:
        """Types of ``service`` once it is in the graph; [] if it did not appear in time."""
        found: list[str] = []

        def present() -> bool:
            found[:] = self.services().get(service, [])
            return bool(found)

        self.spin_until(present, timeout)
        return list(found)

    def wait_for_node(self, full_name: str, timeout: float | None) -> bool:
        return self.spin_until(lambda: full_name in self.node_names(), timeout)

    def settle_endpoints(self, snapshot: Callable[[], Any], min_time: float = 0.3,
                         quiet_time: float = QUIET_TIME,
                         max_time: float = 2.0) -> None:
        """Spin until ``snapshot()`` (e.g. a node's endpoints) stops changing."""
        start = time.monotonic()
        last = snapshot()
        changed_at = start
        while True:
            self.spin_once(0.05)
            now = time.monotonic()
            current = snapshot()
            if current != last:
                last, changed_at = current, now
            if now - start >= max_time:
                return
            if now - start >= min_time and now - changed_at >= quiet_time:
                return

    def call_service(self, srv_type: Any, service: str, request: Any, timeout: float) -> Any:
        """Call ``service`` and return the response.

        Raises:
            CliError: the service is not available within ``timeout`` [s], or does not
                answer within ``timeout`` after the request.
        """
        client = self.node.create_client(srv_type, service)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                raise cli_error(f"service '{service}' is not available (waited {timeout:g} s)")
            future = client.call_async(request)
            if not self.spin_until(future.done, timeout):
                raise cli_error(f"service '{service}' did not answer within {timeout:g} s")
            if future.exception() is not None:
                raise cli_error(f"service '{service}' failed: {future.exception()}")
            return future.result()
        finally:
            self.node.destroy_client(client)


def add_timeout(parser: argparse.ArgumentParser, what: str, note: str = "") -> None:
    """The ``--timeout`` option [s, finite, >= 0]: help "seconds to wait ``what`` (default
    :data:`DEFAULT_TIMEOUT`)``note``"."""
    parser.add_argument("--timeout", type=non_negative_number, default=DEFAULT_TIMEOUT,
                        help=f"seconds to wait {what} (default {DEFAULT_TIMEOUT:g}){note}")


def add_spin_time(parser: argparse.ArgumentParser) -> None:
    """The listings' ``--spin-time`` option (minimum discovery wait, :data:`DISCOVERY_TIME`)."""
    parser.add_argument("--spin-time", type=non_negative_number, default=DISCOVERY_TIME,
                        help=f"minimum time to wait for discovery [s] (default {DISCOVERY_TIME:g})")


def visible_names(names_and_types: dict[str, list[str]],
                  include_hidden: bool) -> dict[str, list[str]]:
    """Sorted ``{name: types}`` without hidden names (a part starting with ``_``) unless asked."""
    return {name: types for name, types in sorted(names_and_types.items())
            if include_hidden or not is_hidden_name(name)}


def normalized_type(type_name: str, kind: str) -> str:
    """``pkg/kind/Name`` of a user's type argument, or a one-line CLI error."""
    from nao_bringup.interfaces import InterfaceError, full_type_name

    try:
        return full_type_name(type_name, kind)
    except InterfaceError as error:
        raise cli_error(str(error)) from None


def print_names_of_type(names_and_types: dict[str, list[str]], wanted: str,
                        count_only: bool) -> int:
    """``topic find`` / ``service find``: the names offering type ``wanted`` (or their count)."""
    names = [name for name, types in names_and_types.items() if wanted in types]
    if count_only:
        print(len(names))
    else:
        for name in names:
            print(name)
    return 0


def print_types(types: list[str], what: str, name: str, timeout: float) -> int:
    """``topic type`` / ``service type``: the types of ``name`` (found within ``timeout``)."""
    if not types:
        raise cli_error(f"unknown {what} '{name}' (waited {timeout:g} s)")
    for type_name in types:
        print(type_name)
    return 0


def run_with_node(verb: str, body: Callable[[CliSession], int | None],
                  own_sigint: bool = False) -> int:
    """Create the CLI node, run ``body(session)`` and always shut rclpy down.

    Ctrl-C (SIGINT) or SIGTERM end a command normally (exit code 0, no traceback);
    :class:`CliError` raised by ``body`` propagates to ``main``. With ``own_sigint`` rclpy
    handles only SIGTERM: Ctrl-C raises ``KeyboardInterrupt`` in ``body``, which can still use
    the node to clean up (``action send_goal`` cancels its goal); one that ``body`` does not
    catch ends the command with 130.
    """
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions

    from nao_common.lean_spin_node import until_shutdown

    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.SIGTERM if own_sigint
               else SignalHandlerOptions.ALL)
    node = executor = None
    code = 1  # what an exception (a CliError: main prints it) ends with
    try:
        with until_shutdown():
            node = Node(unique_node_name(verb), start_parameter_services=False,
                        enable_rosout=False)
            executor = SingleThreadedExecutor()
            executor.add_node(node)
            try:
                code = int(body(CliSession(node, executor)) or 0)
            except KeyboardInterrupt:
                if not own_sigint:
                    raise
                # Ctrl-C where body has no handler of its own (a print just before its
                # wait, say): interrupted, not the success the shutdown below would report
                code = 130
            return code
        code = 0
        return 0  # ended by SIGINT / SIGTERM
    finally:
        # The command's work is done: a teardown that hangs (a fresh clone's `param set`
        # printed its success and then did not exit for 60 s) must not keep it alive.
        watchdog = threading.Timer(TEARDOWN_TIMEOUT, _exit_now, args=(lambda: code,))
        watchdog.daemon = True
        watchdog.start()
        # The executor first: left to the garbage collector after rclpy shut down, its
        # __del__ printed "Exception ignored ... InvalidHandle" tracebacks.
        if executor is not None:
            executor.shutdown(timeout_sec=TEARDOWN_TIMEOUT)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        watchdog.cancel()


TEARDOWN_TIMEOUT = 10.0  # s the CLI node's teardown may take before the process just exits


def _exit_now(code: Callable[[], int]) -> None:
    """End the process with ``code()`` now (DDS resources go with it)."""
    print("nao: the ROS teardown did not finish; exiting", file=sys.stderr, flush=True)
    sys.stdout.flush()
    os._exit(code())


# ---------------------------------------------------------------------- QoS options


def add_qos_arguments(parser: argparse.ArgumentParser, entity: str,
                      default_profile: str | None) -> None:
    """``--qos-profile/-reliability/-durability/-depth/-history`` as in ros2cli.

    ``default_profile`` None means: adapt to the endpoints already on the topic.
    """
    default_text = default_profile or "adapt to the publishers on the topic"
    parser.add_argument("--qos-profile", choices=QOS_PROFILES, default=None,
                        help=f"QoS preset profile to {entity} with (default: {default_text})")
    parser.add_argument("--qos-reliability", choices=QOS_RELIABILITY, default=None,
                        help="reliability (overrides the profile's)")
    parser.add_argument("--qos-durability", choices=QOS_DURABILITY, default=None,
                        help="durability (overrides the profile's)")
    parser.add_argument("--qos-depth", type=int, metavar="N", default=None,
                        help="queue depth (overrides the profile's)")
    parser.add_argument("--qos-history", choices=QOS_HISTORY, default=None,
                        help="history (overrides the profile's)")
    parser.set_defaults(_qos_default_profile=default_profile)


def qos_given(args: argparse.Namespace) -> bool:
    return any(getattr(args, f"qos_{key}") is not None
               for key in ("profile", "reliability", "durability", "depth", "history"))


def _preset(name: str) -> Any:
    from rclpy import qos

    presets = {
        "system_default": qos.qos_profile_system_default,
        "sensor_data": qos.qos_profile_sensor_data,
        "services_default": qos.qos_profile_services_default,
        "parameters": qos.qos_profile_parameters,
        "parameter_events": qos.qos_profile_parameter_events,
        "action_status_default": qos.qos_profile_action_status_default,
        "best_available": qos.qos_profile_best_available,
    }
    base = presets[name]
    return qos.QoSProfile(
        history=base.history, depth=base.depth, reliability=base.reliability,
        durability=base.durability,
    )


def adapted_qos(session: CliSession, topic: str) -> Any:
    """Subscription QoS that matches every publisher on ``topic`` (ros2 echo's default).

    Reliable only if all publishers are reliable, transient local only if all are.
    """
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    publishers = session.node.get_publishers_info_by_topic(topic)
    profile = QoSProfile(depth=10)
    if publishers:
        if all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in publishers):
            profile.reliability = ReliabilityPolicy.RELIABLE
        else:
            profile.reliability = ReliabilityPolicy.BEST_EFFORT
        if all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers):
            profile.durability = DurabilityPolicy.TRANSIENT_LOCAL
        else:
            profile.durability = DurabilityPolicy.VOLATILE
    return profile


def qos_from_args(args: argparse.Namespace, session: CliSession | None = None,
                  topic: str | None = None) -> Any:
    """The QoS profile the ``--qos-*`` options ask for (see :func:`add_qos_arguments`)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy

    profile_name = args.qos_profile or args._qos_default_profile
    if profile_name is None and session is not None and topic is not None:
        profile = adapted_qos(session, topic)
    else:
        profile = _preset(profile_name or "system_default")
    if args.qos_reliability:
        profile.reliability = ReliabilityPolicy[args.qos_reliability.upper()]
    if args.qos_durability:
        profile.durability = DurabilityPolicy[args.qos_durability.upper()]
    if args.qos_history:
        profile.history = HistoryPolicy[args.qos_history.upper()]
    if args.qos_depth is not None:
        if args.qos_depth < 0:
            raise cli_error("--qos-depth must be >= 0")
        profile.depth = args.qos_depth
    elif profile.durability == DurabilityPolicy.TRANSIENT_LOCAL and profile.depth == 0:
        profile.depth = 1
    return profile


def describe_qos(profile: Any, indent: str = "  ") -> str:
    """Multi-line text of a QoS profile, in ``ros2 topic info -v`` style."""

    def policy(value: Any) -> str:
        return getattr(value, "name", str(value))

    def duration(value: Any) -> str:
        nanoseconds = getattr(value, "nanoseconds", 0)
        if nanoseconds <= 0 or nanoseconds >= 0x7FFFFFFFFFFFFFFF:
            return "Infinite"
        return f"{nanoseconds} nanoseconds"

    lines = [
        f"Reliability: {policy(profile.reliability)}",
        f"History (Depth): {policy(profile.history)} ({profile.depth})",
        f"Durability: {policy(profile.durability)}",
        f"Lifespan: {duration(profile.lifespan)}",
        f"Deadline: {duration(profile.deadline)}",
        f"Liveliness: {policy(profile.liveliness)}",
        f"Liveliness lease duration: {duration(profile.liveliness_lease_duration)}",
    ]
    return "\n".join(indent + line for line in lines)
