"""``nao interface``: list, packages, package, show, proto (``ros2 interface`` syntax).

Reads the ament index of the installed prefixes; no DDS, no rclpy.
"""

from __future__ import annotations

import argparse

from nao_bringup.cli._graph import cli_error
from nao_bringup.interfaces import KINDS, InterfaceError, get_interface, split_type_name

_TITLES = {"msg": "Messages:", "srv": "Services:", "action": "Actions:"}


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("interface", help="installed message/service/action types")
    verbs = parser.add_subparsers(dest="interface_verb", metavar="VERB")
    verbs.required = True

    p = verbs.add_parser("list", help="list every installed interface")
    only = p.add_mutually_exclusive_group()
    only.add_argument("-m", "--only-msgs", action="store_true", help="messages only")
    only.add_argument("-s", "--only-srvs", action="store_true", help="services only")
    only.add_argument("-a", "--only-actions", action="store_true", help="actions only")
    p.set_defaults(func=_list)

    p = verbs.add_parser("packages", help="list the packages that define interfaces")
    p.set_defaults(func=_packages)

    p = verbs.add_parser("package", help="list the interfaces of one package")
    p.add_argument("package_name")
    p.set_defaults(func=_package)

    p = verbs.add_parser("show", help="print the definition of an interface")
    p.add_argument("type", help="e.g. nao_msgs/msg/Footstep (or nao_msgs/Footstep)")
    comments = p.add_mutually_exclusive_group()
    comments.add_argument("--all-comments", action="store_true",
                          help="keep the comments of nested definitions too")
    comments.add_argument("--no-comments", action="store_true", help="drop all comments")
    p.set_defaults(func=_show)

    p = verbs.add_parser("proto", help="print a YAML prototype of a message or request")
    p.add_argument("type")
    p.add_argument("--no-quotes", action="store_true", help="without the outer quotes")
    p.set_defaults(func=_proto)


def _resolve(type_name: str) -> tuple[str, str]:
    """``(pkg/kind/Name, kind)`` of a full or short (``pkg/Name``) type name."""
    try:
        parts = type_name.strip().split("/")
        if len(parts) == 3:
            package, kind, name = split_type_name(type_name)
            get_interface(type_name, kind)
            return f"{package}/{kind}/{name}", kind
        for kind in KINDS:
            try:
                get_interface(type_name, kind)
            except InterfaceError:
                continue
            package, kind, name = split_type_name(type_name, kind)
            return f"{package}/{kind}/{name}", kind
        split_type_name(type_name)  # malformed names get their own message
    except InterfaceError as error:
        raise cli_error(str(error)) from None
    raise cli_error(f"unknown interface type '{type_name}'")


def _list(args: argparse.Namespace) -> int:
    from nao_bringup.interface_index import list_interfaces

    kinds = KINDS
    if args.only_msgs:
        kinds = ("msg",)
    elif args.only_srvs:
        kinds = ("srv",)
    elif args.only_actions:
        kinds = ("action",)
    for kind, names in list_interfaces(kinds).items():
        print(_TITLES[kind])
        for name in names:
            print(f"    {name}")
    return 0


def _packages(args: argparse.Namespace) -> int:
    from nao_bringup.interface_index import interface_packages

    for package in interface_packages():
        print(package)
    return 0


def _package(args: argparse.Namespace) -> int:
    from nao_bringup.interface_index import package_interfaces

    try:
        names = package_interfaces(args.package_name)
    except InterfaceError as error:
        raise cli_error(str(error)) from None
    for name in names:
        print(name)
    return 0


def _show(args: argparse.Namespace) -> int:
    from nao_bringup.interface_index import show_definition

    full, kind = _resolve(args.type)
    try:
        text = show_definition(full, kind, all_comments=args.all_comments,
                               no_comments=args.no_comments)
    except InterfaceError as error:
        raise cli_error(str(error)) from None
    print(text)
    return 0


def _proto(args: argparse.Namespace) -> int:
    from nao_bringup.message_yaml import message_to_yaml

    full, kind = _resolve(args.type)
    cls = get_interface(full, kind)
    if kind == "srv":
        cls = cls.Request
    elif kind == "action":
        cls = cls.Goal
    text = message_to_yaml(cls())
    # as ros2 interface proto: the YAML in double quotes, ready to paste as a shell argument
    print(text if args.no_quotes else f'"{text}"')
    return 0
