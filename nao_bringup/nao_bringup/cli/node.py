"""``nao node``: list, info (``ros2 node`` syntax)."""

from __future__ import annotations

import argparse
from typing import Any

from nao_bringup.cli import _graph
from nao_bringup.cli._graph import CliSession, cli_error


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("node", help="inspect nodes (ros2 node)")
    verbs = parser.add_subparsers(dest="node_verb", metavar="VERB")
    verbs.required = True

    p = verbs.add_parser("list", help="list the nodes of the graph")
    p.add_argument("-a", "--all", action="store_true",
                   help="also list hidden nodes (name starts with '_')")
    p.add_argument("-c", "--count-nodes", action="store_true", help="only print the count")
    _graph.add_spin_time(p)
    p.set_defaults(func=_list)

    p = verbs.add_parser("info", help="publishers, subscribers, services, actions of a node")
    p.add_argument("node_name", help="e.g. /talker or /nao/walker")
    p.add_argument("--include-hidden", action="store_true",
                   help="also show hidden topics and services")
    _graph.add_timeout(p, "for the node")
    p.set_defaults(func=_info)


def _list(args: argparse.Namespace) -> int:
    def body(session: CliSession) -> int:
        session.settle_graph(args.spin_time)
        names = [n for n in session.node_names() if args.all or not _graph.is_hidden_name(n)]
        if args.count_nodes:
            print(len(names))
            return 0
        for name in names:
            print(name)
        return 0

    return _graph.run_with_node("node", body)


def _node_endpoints(session: CliSession, name: str, namespace: str) -> dict[str, list]:
    from rclpy.action import graph as action_graph

    node = session.node
    try:
        return {
            "Subscribers": node.get_subscriber_names_and_types_by_node(name, namespace),
            "Publishers": node.get_publisher_names_and_types_by_node(name, namespace),
            "Service Servers": node.get_service_names_and_types_by_node(name, namespace),
            "Service Clients": node.get_client_names_and_types_by_node(name, namespace),
            "Action Servers": action_graph.get_action_server_names_and_types_by_node(
                node, name, namespace),
            "Action Clients": action_graph.get_action_client_names_and_types_by_node(
                node, name, namespace),
        }
    except Exception as error:  # NodeNameNonExistentError: the node left meanwhile
        raise cli_error(f"node '{_graph.join_node_name(namespace, name)}' is gone: "
                        f"{error}") from None


def _sorted_entries(entries: list[Any], include_hidden: bool) -> list[tuple[str, list[str]]]:
    return sorted((name, list(types)) for name, types in entries
                  if include_hidden or not _graph.is_hidden_name(name))


def _info(args: argparse.Namespace) -> int:
    namespace, name = _graph.split_node_name(args.node_name)
    full_name = _graph.join_node_name(namespace, name)

    def body(session: CliSession) -> int:
        if not session.wait_for_node(full_name, args.timeout):
            raise cli_error(f"unable to find node '{full_name}' (waited {args.timeout:g} s)")
        session.settle_endpoints(lambda: repr(_node_endpoints(session, name, namespace)))
        print(full_name)
        for title, entries in _node_endpoints(session, name, namespace).items():
            print(f"  {title}:")
            for entry_name, types in _sorted_entries(entries, args.include_hidden):
                print(f"    {entry_name}: {', '.join(types)}")
        return 0

    return _graph.run_with_node("node", body)
