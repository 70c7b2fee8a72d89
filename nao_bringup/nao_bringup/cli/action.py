"""``nao action``: list, type, info, send_goal (``ros2 action`` syntax).

An action ``/a`` is three services (``/a/_action/send_goal``, ``cancel_goal``, ``get_result``)
and two topics (``feedback``, ``status``); the graph reports it by its name and type.
``send_goal`` prints the goal, the feedback (``-f``) and the result as YAML, and the final
status, as ros2cli does; its exit code is 0 only when the goal SUCCEEDED.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

from nao_bringup.cli import _graph
from nao_bringup.cli._graph import CliSession, cli_error
from nao_bringup.message_yaml import (
    MessageYamlError,
    message_from_dict,
    message_to_yaml,
    parse_yaml,
)

STATUS_NAMES = {0: "UNKNOWN", 1: "ACCEPTED", 2: "EXECUTING", 3: "CANCELING", 4: "SUCCEEDED",
                5: "CANCELED", 6: "ABORTED"}
"""``action_msgs/msg/GoalStatus`` codes."""
STATUS_SUCCEEDED = 4


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("action", help="inspect actions and send goals (ros2 action)")
    verbs = parser.add_subparsers(dest="action_verb", metavar="VERB")
    verbs.required = True

    p = verbs.add_parser("list", help="list the actions of the graph")
    p.add_argument("-t", "--show-types", action="store_true", help="also print the types")
    p.add_argument("-c", "--count-actions", action="store_true", help="only print the count")
    _graph.add_spin_time(p)
    p.set_defaults(func=_list)

    p = verbs.add_parser("type", help="type of an action")
    p.add_argument("action_name")
    _graph.add_timeout(p, "for the action")
    p.set_defaults(func=_type)

    p = verbs.add_parser("info", help="servers and clients of an action")
    p.add_argument("action_name")
    p.add_argument("-t", "--show-types", action="store_true", help="also print the types")
    p.add_argument("-c", "--count", action="store_true", help="only print the counts")
    _graph.add_spin_time(p)
    p.set_defaults(func=_info)

    p = verbs.add_parser("send_goal", help="send a goal given as YAML and wait for the result")
    p.add_argument("action_name")
    p.add_argument("action_type", help="type, e.g. nao_msgs/action/ExecuteFootsteps")
    p.add_argument("goal", nargs="?", default="{}",
                   help="goal fields in YAML, e.g. \"{order: 5}\" (default: all defaults)")
    p.add_argument("-f", "--feedback", action="store_true", help="print the feedback")
    _graph.add_timeout(p, "for the action server and for the goal's acceptance",
                       "; the result is awaited without limit (Ctrl-C cancels the goal), "
                       "unless the server leaves the graph for 2 s (exit 1)")
    p.set_defaults(func=_send_goal)


def _actions(session: CliSession) -> dict[str, list[str]]:
    from rclpy.action.graph import get_action_names_and_types

    return _graph.visible_names(dict(get_action_names_and_types(session.node)), False)


def _list(args: argparse.Namespace) -> int:
    def body(session: CliSession) -> int:
        session.settle_graph(args.spin_time)
        actions = _actions(session)
        if args.count_actions:
            print(len(actions))
            return 0
        for name, types in actions.items():
            print(f"{name} [{', '.join(types)}]" if args.show_types else name)
        return 0

    return _graph.run_with_node("action", body)


def _type(args: argparse.Namespace) -> int:
    def body(session: CliSession) -> int:
        name = session.resolve_service(args.action_name)
        found: list[str] = []

        def present() -> bool:
            found[:] = _actions(session).get(name, [])
            return bool(found)

        session.spin_until(present, args.timeout)
        return _graph.print_types(found, "action", name, args.timeout)

    return _graph.run_with_node("action", body)


def _info(args: argparse.Namespace) -> int:
    from rclpy.action.graph import (
        get_action_client_names_and_types_by_node,
        get_action_server_names_and_types_by_node,
    )

    def body(session: CliSession) -> int:
        session.settle_graph(args.spin_time)
        name = session.resolve_service(args.action_name)
        roles: dict[str, list[tuple[str, str]]] = {"clients": [], "servers": []}
        for node in session.node_names():
            namespace, node_name = _graph.split_node_name(node)
            for role, query in (("clients", get_action_client_names_and_types_by_node),
                                ("servers", get_action_server_names_and_types_by_node)):
                for action, types in query(session.node, node_name, namespace):
                    if action == name:
                        roles[role].append((node, ", ".join(types)))
        if not roles["clients"] and not roles["servers"]:
            raise cli_error(f"unknown action '{name}' (waited {args.spin_time:g} s)")
        print(f"Action: {name}")
        for role, title in (("clients", "Action clients"), ("servers", "Action servers")):
            print(f"{title}: {len(roles[role])}")
            if not args.count:
                for node, types in roles[role]:
                    print(f"    {node} [{types}]" if args.show_types else f"    {node}")
        return 0

    return _graph.run_with_node("action", body)


def _send_goal(args: argparse.Namespace) -> int:
    action_type = _action_class(args.action_type)
    try:
        values = parse_yaml(args.goal, "GOAL")
        goal = message_from_dict(action_type.Goal, {} if values is None else values)
    except MessageYamlError as error:
        raise cli_error(f"failed to populate goal: {error}") from None

    def body(session: CliSession) -> int:
        from nao_common.action_client import ActionClient

        name = session.resolve_service(args.action_name)
        client = ActionClient(session.node, action_type, name)
        try:
            print("Waiting for an action server to become available...", flush=True)
            try:
                ready = session.spin_until(client.server_is_ready, args.timeout)
            except KeyboardInterrupt:  # Ctrl-C before any goal was sent: interrupted
                return 130
            if not ready:
                raise cli_error(f"action server '{name}' is not available "
                                f"(waited {args.timeout:g} s)")
            print("Sending goal:")
            print(_indented(message_to_yaml(goal)), flush=True)
            feedback = _print_feedback if args.feedback else None
            sent = client.send_goal_async(goal, feedback_callback=feedback)
            try:
                answered = session.spin_until(sent.done, args.timeout)
            except KeyboardInterrupt:  # the server may still accept it: then cancel it
                if session.spin_until(sent.done, CANCEL_TIMEOUT) and sent.result().accepted:
                    handle = sent.result()
                    return _cancel(session, handle, handle.get_result_async())
                return 130
            if not answered:
                raise cli_error(f"action server '{name}' did not answer the goal within "
                                f"{args.timeout:g} s")
            handle = sent.result()
            if not handle.accepted:
                print("Goal was rejected.", flush=True)
                return 1
            print(f"Goal accepted with ID: {bytes(handle.goal_id.uuid).hex()}\n", flush=True)
            result = handle.get_result_async()
            gone = _ServerWatch(client)
            try:
                session.spin_until(lambda: result.done() or gone(), None)
            except KeyboardInterrupt:  # Ctrl-C: the goal must not go on without us (ros2cli)
                return _cancel(session, handle, result)
            if not result.done():
                raise cli_error(f"action server '{name}' went away while the goal was running "
                                f"(gone for {SERVER_GONE_AFTER:g} s): no result")
            response = result.result()
            print("Result:")
            print(_indented(message_to_yaml(response.result)))
            status = STATUS_NAMES.get(response.status, str(response.status))
            print(f"Goal finished with status: {status}", flush=True)
            return 0 if response.status == STATUS_SUCCEEDED else 1
        finally:
            client.destroy()

    return _graph.run_with_node("action", body, own_sigint=True)


CANCEL_TIMEOUT = 5.0  # s to wait for the cancel's answer and then for the final result
SERVER_GONE_AFTER = 2.0  # s without an action server before a running goal counts as lost


class _ServerWatch:
    """Called while a result is awaited: True once the action server has been missing from
    the graph for ``SERVER_GONE_AFTER`` s in a row (its process ended: no result will come)."""

    def __init__(self, client: Any) -> None:
        self.client = client
        self.missing_since: float | None = None

    def __call__(self) -> bool:
        if self.client.server_is_ready():
            self.missing_since = None
            return False
        now = time.monotonic()
        if self.missing_since is None:
            self.missing_since = now
        return now - self.missing_since >= SERVER_GONE_AFTER


def _cancel(session: CliSession, handle: Any, result: Any) -> int:
    """Cancel an accepted goal after Ctrl-C; exit code 130 (interrupted), also when the goal
    ended meanwhile."""
    print("Canceling goal...", flush=True)
    cancel = handle.cancel_goal_async()
    if not session.spin_until(cancel.done, CANCEL_TIMEOUT):
        raise cli_error(f"no answer to the cancel request within {CANCEL_TIMEOUT:g} s")
    if not cancel.result().goals_canceling:
        print("Goal could not be canceled (it had ended).", flush=True)
    if session.spin_until(result.done, CANCEL_TIMEOUT):
        status = STATUS_NAMES.get(result.result().status, str(result.result().status))
        print(f"Goal finished with status: {status}", flush=True)
    return 130


def _action_class(type_name: str) -> Any:
    from nao_bringup.interfaces import InterfaceError, get_action_class

    try:
        return get_action_class(type_name)
    except InterfaceError as error:
        raise cli_error(str(error)) from None


def _print_feedback(message: Any) -> None:
    print("Feedback:")
    print(_indented(message_to_yaml(message.feedback)), flush=True)


def _indented(text: str) -> str:
    return "\n".join("    " + line for line in text.rstrip("\n").splitlines())
