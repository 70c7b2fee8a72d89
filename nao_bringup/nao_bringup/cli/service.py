"""``nao service``: list, type, find, call (``ros2 service`` syntax)."""

from __future__ import annotations

import argparse
from typing import Any

from nao_bringup.cli import _graph
from nao_bringup.cli._graph import CliSession, cli_error
from nao_bringup.interfaces import type_name_of
from nao_bringup.message_yaml import (
    MessageYamlError,
    message_from_dict,
    message_to_yaml,
    parse_yaml,
)

NOTICE_AFTER = 1.0
"""``service call`` says it is waiting once the service is missing for this long [s]."""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("service", help="inspect and call services (ros2 service)")
    verbs = parser.add_subparsers(dest="service_verb", metavar="VERB")
    verbs.required = True

    p = verbs.add_parser("list", help="list the services of the graph")
    p.add_argument("-t", "--show-types", action="store_true", help="also print the types")
    p.add_argument("-c", "--count-services", action="store_true", help="only print the count")
    p.add_argument("--include-hidden-services", action="store_true",
                   help="also list hidden services (a name component starts with '_')")
    _graph.add_spin_time(p)
    p.set_defaults(func=_list)

    p = verbs.add_parser("type", help="type of a service")
    p.add_argument("service_name")
    _graph.add_timeout(p, "for the service")
    p.set_defaults(func=_type)

    p = verbs.add_parser("find", help="services of a given type")
    p.add_argument("service_type")
    p.add_argument("-c", "--count-services", action="store_true")
    p.add_argument("--include-hidden-services", action="store_true")
    _graph.add_spin_time(p)
    p.set_defaults(func=_find)

    p = verbs.add_parser("call", help="call a service with a request given as YAML")
    p.add_argument("service_name")
    p.add_argument("service_type", help="type, e.g. std_srvs/srv/SetBool")
    p.add_argument("values", nargs="?", default="{}",
                   help="request fields in YAML, e.g. \"{data: true}\" (default: all defaults)")
    _graph.add_timeout(p, "for the service, and then for its response")
    p.set_defaults(func=_call)


def _visible(session: CliSession, include_hidden: bool) -> dict[str, list[str]]:
    return _graph.visible_names(session.services(), include_hidden)


def _list(args: argparse.Namespace) -> int:
    def body(session: CliSession) -> int:
        session.settle_graph(args.spin_time)
        services = _visible(session, args.include_hidden_services)
        if args.count_services:
            print(len(services))
            return 0
        for name, types in services.items():
            print(f"{name} [{', '.join(types)}]" if args.show_types else name)
        return 0

    return _graph.run_with_node("service", body)


def _find(args: argparse.Namespace) -> int:
    wanted = _graph.normalized_type(args.service_type, "srv")  # fail before waiting for the graph

    def body(session: CliSession) -> int:
        session.settle_graph(args.spin_time)
        visible = _visible(session, args.include_hidden_services)
        return _graph.print_names_of_type(visible, wanted, args.count_services)

    return _graph.run_with_node("service", body)


def _type(args: argparse.Namespace) -> int:
    def body(session: CliSession) -> int:
        service = session.resolve_service(args.service_name)
        return _graph.print_types(session.wait_for_service(service, args.timeout), "service",
                                  service, args.timeout)

    return _graph.run_with_node("service", body)


def _call(args: argparse.Namespace) -> int:
    srv_type = _graph.service_class(args.service_type)
    try:
        values = parse_yaml(args.values, "VALUES")
        request = message_from_dict(srv_type.Request, {} if values is None else values)
    except MessageYamlError as error:
        raise cli_error(f"failed to populate request: {error}") from None

    def body(session: CliSession) -> int:
        try:
            return _call_service(session, args, srv_type, request)
        except KeyboardInterrupt:  # Ctrl-C while waiting: interrupted, not a success
            return 130

    return _graph.run_with_node("service", body, own_sigint=True)


def _call_service(session: CliSession, args: argparse.Namespace, srv_type: Any,
                  request: Any) -> int:
    """Wait for the service, call it and print the response (see :func:`_call`)."""
    service = session.resolve_service(args.service_name)
    client = session.node.create_client(srv_type, service)
    if not client.wait_for_service(timeout_sec=min(NOTICE_AFTER, args.timeout)):
        print("waiting for service to become available...", flush=True)
        remaining = max(0.0, args.timeout - NOTICE_AFTER)
        if not client.wait_for_service(timeout_sec=remaining):
            # the graph lists our own client too: any other type is a server's
            ours = type_name_of(srv_type)
            other = [t for t in session.services().get(service, []) if t != ours]
            if other:
                raise cli_error(f"service '{service}' is {', '.join(other)}, not "
                                f"{args.service_type}")
            raise cli_error(f"service '{service}' is not available "
                            f"(waited {args.timeout:g} s)")
    print(f"requester: making request: {request!r}\n", flush=True)
    future = client.call_async(request)
    if not session.spin_until(future.done, args.timeout):
        raise cli_error(f"service '{service}' did not answer within {args.timeout:g} s")
    if future.exception() is not None:
        raise cli_error(f"service '{service}' failed: {future.exception()}")
    print("response:")
    print(message_to_yaml(future.result()), end="", flush=True)
    return 0
