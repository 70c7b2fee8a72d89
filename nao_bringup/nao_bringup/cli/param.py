"""``nao param``: list, get, set, describe, dump, load (``ros2 param`` syntax).

Talks to a node's parameter services (``/<node>/list_parameters``, ``get_parameters``,
``set_parameters``, ``describe_parameters`` of ``rcl_interfaces``), which every rclpy
and rclcpp node offers unless started without them.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import yaml

from nao_bringup.cli import _graph
from nao_bringup.cli._graph import CliSession, cli_error
from nao_bringup.yaml_errors import yaml_problem

RESEND = 2.0  # s without an answer before a parameter request is sent again

# rcl_interfaces/msg/ParameterType values and the field of ParameterValue holding each.
_VALUE_FIELDS = {
    1: ("bool_value", "Boolean value is", "boolean"),
    2: ("integer_value", "Integer value is", "integer"),
    3: ("double_value", "Double value is", "double"),
    4: ("string_value", "String value is", "string"),
    5: ("byte_array_value", "Byte values are", "byte array"),
    6: ("bool_array_value", "Boolean values are", "boolean array"),
    7: ("integer_array_value", "Integer values are", "integer array"),
    8: ("double_array_value", "Double values are", "double array"),
    9: ("string_array_value", "String values are", "string array"),
}


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("param", help="get and set node parameters (ros2 param)")
    verbs = parser.add_subparsers(dest="param_verb", metavar="VERB")
    verbs.required = True

    p = verbs.add_parser("list", help="list the parameters of a node (or of every node)")
    p.add_argument("node_name", nargs="?", default=None)
    p.add_argument("--param-prefixes", nargs="+", default=[], help="only names with these prefixes")
    _add_timeout(p)
    p.set_defaults(func=_list)

    p = verbs.add_parser("get", help="value of a parameter")
    p.add_argument("node_name")
    p.add_argument("parameter_name")
    p.add_argument("--hide-type", action="store_true", help="print the value only")
    _add_timeout(p)
    p.set_defaults(func=_get)

    p = verbs.add_parser("set", help="set a parameter (VALUE is parsed as YAML)")
    p.add_argument("node_name")
    p.add_argument("parameter_name")
    p.add_argument("value", help="e.g. 3, 0.5, true, hello, '[1, 2]'")
    _add_timeout(p)
    p.set_defaults(func=_set)

    p = verbs.add_parser("describe", help="descriptor of a parameter")
    p.add_argument("node_name")
    p.add_argument("parameter_names", nargs="+")
    _add_timeout(p)
    p.set_defaults(func=_describe)

    p = verbs.add_parser("dump", help="all parameters of a node as a params file (YAML)")
    p.add_argument("node_name")
    _add_timeout(p)
    p.set_defaults(func=_dump)

    p = verbs.add_parser("load", help="set parameters of a node from a params file")
    p.add_argument("node_name")
    p.add_argument("parameter_file")
    _add_timeout(p)
    p.set_defaults(func=_load)


def _add_timeout(parser: argparse.ArgumentParser) -> None:
    _graph.add_timeout(parser, "for the node's parameter services")


# ---------------------------------------------------------------------------- values


def value_to_python(value: Any) -> Any:
    """Python value of an ``rcl_interfaces/msg/ParameterValue`` (None when not set)."""
    entry = _VALUE_FIELDS.get(value.type)
    if entry is None:
        return None
    raw = getattr(value, entry[0])
    if value.type == 5:
        return [b[0] if isinstance(b, bytes) else int(b) for b in raw]
    if value.type >= 6:
        return [v.item() if hasattr(v, "item") else v for v in raw]
    return raw


INT64 = (-2 ** 63, 2 ** 63 - 1)  # a ParameterValue's integer_value


def python_to_value(value: Any, text: str | None = None) -> Any:
    """``ParameterValue`` of a Python value (YAML-parsed), as ``ros2 param set`` types it.

    Homogeneous lists become arrays; anything else that is not bool/int/float/str
    (mixed lists, mappings) is set as the string ``text``.
    """
    from rcl_interfaces.msg import ParameterValue

    integers = [value] if isinstance(value, int) else value if isinstance(value, list) else []
    for v in integers:
        if isinstance(v, int) and not isinstance(v, bool) and not INT64[0] <= v <= INT64[1]:
            raise cli_error(f"integer {v} is outside a parameter's 64-bit range")
    result = ParameterValue()
    if isinstance(value, bool):
        result.type, result.bool_value = 1, value
    elif isinstance(value, int):
        result.type, result.integer_value = 2, value
    elif isinstance(value, float):
        result.type, result.double_value = 3, value
    elif isinstance(value, str):
        result.type, result.string_value = 4, value
    elif isinstance(value, list) and value and all(isinstance(v, bool) for v in value):
        result.type, result.bool_array_value = 6, value
    elif isinstance(value, list) and all(isinstance(v, int) and not isinstance(v, bool)
                                         for v in value):
        result.type, result.integer_array_value = 7, value
    elif isinstance(value, list) and all(isinstance(v, int | float) and not isinstance(v, bool)
                                         for v in value):
        result.type, result.double_array_value = 8, [float(v) for v in value]
    elif isinstance(value, list) and all(isinstance(v, str) for v in value):
        result.type, result.string_array_value = 9, value
    else:
        result.type, result.string_value = 4, text if text is not None else str(value)
    return result


def parse_value_text(text: str) -> Any:
    """``ParameterValue`` for a command-line VALUE: YAML, falling back to the plain string."""
    try:
        parsed = yaml.safe_load(text)
    except yaml.YAMLError:
        parsed = text
    if parsed is None:
        parsed = text
    return python_to_value(parsed, text)


def _nest(flat: dict[str, Any]) -> dict[str, Any]:
    """``{'a.b': 1}`` -> ``{'a': {'b': 1}}``; names that clash with a group stay dotted."""
    tree: dict[str, Any] = {}
    for name in sorted(flat):
        parts = name.split(".")
        node = tree
        for part in parts[:-1]:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                node = None
                break
            node = child
        if node is None or (parts[-1] in node and isinstance(node[parts[-1]], dict)):
            tree[name] = flat[name]
        else:
            node[parts[-1]] = flat[name]
    return tree


def _flatten(tree: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, dict):
            flat.update(_flatten(value, name))
        else:
            flat[name] = value
    return flat


# ---------------------------------------------------------------------------- services


class _ParameterClient:
    """Calls the parameter services of one node through a CLI session."""

    def __init__(self, session: CliSession, node_name: str, timeout: float) -> None:
        namespace, name = _graph.split_node_name(node_name)
        self.node = _graph.join_node_name(namespace, name)
        self.session = session
        self.timeout = timeout

    def call(self, service: str, srv_type: Any, request: Any) -> Any:
        name = f"{self.node}/{service}"
        client = self.session.node.create_client(srv_type, name)
        try:
            if not client.wait_for_service(timeout_sec=self.timeout):
                raise cli_error(f"node '{self.node}' not found or offers no parameter "
                                f"services ('{name}' absent after {self.timeout:g} s)")
            # Parameter requests are idempotent: one that got no answer within RESEND s is
            # sent again (a response can be lost while the server's response writer is still
            # matching the client's reader; a CLI test's `param list` once waited 60 s for it)
            deadline = time.monotonic() + self.timeout
            while True:
                future = client.call_async(request)
                remaining = deadline - time.monotonic()
                if self.session.spin_until(future.done, min(RESEND, max(0.0, remaining))):
                    break
                client.remove_pending_request(future)
                if time.monotonic() >= deadline:
                    raise cli_error(f"'{name}' did not answer within {self.timeout:g} s")
            if future.exception() is not None:
                raise cli_error(f"'{name}' failed: {future.exception()}")
            return future.result()
        finally:
            self.session.node.destroy_client(client)

    def list(self, prefixes: list[str] | None = None) -> list[str]:
        from rcl_interfaces.srv import ListParameters

        response = self.call("list_parameters", ListParameters,
                             ListParameters.Request(prefixes=prefixes or [], depth=0))
        return sorted(response.result.names)

    def get(self, names: list[str]) -> list[Any]:
        from rcl_interfaces.srv import GetParameters

        response = self.call("get_parameters", GetParameters, GetParameters.Request(names=names))
        return list(response.values)

    def set(self, values: dict[str, Any]) -> list[Any]:
        from rcl_interfaces.msg import Parameter
        from rcl_interfaces.srv import SetParameters

        request = SetParameters.Request(
            parameters=[Parameter(name=name, value=value) for name, value in values.items()])
        return list(self.call("set_parameters", SetParameters, request).results)

    def describe(self, names: list[str]) -> list[Any]:
        from rcl_interfaces.srv import DescribeParameters

        response = self.call("describe_parameters", DescribeParameters,
                             DescribeParameters.Request(names=names))
        return list(response.descriptors)


def _with_client(args: argparse.Namespace, body: Any) -> int:
    def run(session: CliSession) -> int:
        return body(_ParameterClient(session, args.node_name, args.timeout))

    return _graph.run_with_node("param", run)


# ---------------------------------------------------------------------------- verbs


def _list(args: argparse.Namespace) -> int:
    if args.node_name is not None:
        def body(client: _ParameterClient) -> int:
            for name in client.list(args.param_prefixes):
                print(f"  {name}")
            return 0

        return _with_client(args, body)

    def all_nodes(session: CliSession) -> int:
        session.settle_graph()
        for node_name in session.node_names():
            if _graph.is_hidden_name(node_name):
                continue
            services = session.services()
            if f"{node_name}/list_parameters" not in services:
                continue
            print(f"{node_name}:")
            for name in _ParameterClient(session, node_name, args.timeout).list(
                    args.param_prefixes):
                print(f"  {name}")
        return 0

    return _graph.run_with_node("param", all_nodes)


def _get(args: argparse.Namespace) -> int:
    def body(client: _ParameterClient) -> int:
        values = client.get([args.parameter_name])
        if not values or values[0].type not in _VALUE_FIELDS:  # as ros2 param get: exit 0
            print("None" if args.hide_type else "Parameter not set.")
            return 0
        value = values[0]
        python_value = value_to_python(value)
        if args.hide_type:
            print(python_value)
        else:
            print(f"{_VALUE_FIELDS[value.type][1]}: {python_value}")
        return 0

    return _with_client(args, body)


def _set(args: argparse.Namespace) -> int:
    value = parse_value_text(args.value)

    def body(client: _ParameterClient) -> int:
        result = client.set({args.parameter_name: value})[0]
        if not result.successful:
            reason = f": {result.reason}" if result.reason else ""
            if "expected 'Type.DOUBLE' got 'Type.INTEGER'" in result.reason:
                reason += f" (write {args.value}.0 for a double)"
            raise cli_error(f"setting parameter '{args.parameter_name}' failed{reason}")
        print("Set parameter successful")
        return 0

    return _with_client(args, body)


def _describe(args: argparse.Namespace) -> int:
    def body(client: _ParameterClient) -> int:
        descriptors = client.describe(args.parameter_names)
        if len(descriptors) != len(args.parameter_names):  # the node answers all or none
            missing = [n for n in args.parameter_names if not client.describe([n])]
            raise cli_error("parameter not declared on the node: "
                            f"{', '.join(missing or args.parameter_names)}")
        for descriptor in descriptors:
            print(f"Parameter name: {descriptor.name}")
            type_name = _VALUE_FIELDS.get(descriptor.type, ("", "", "not set"))[2]
            print(f"  Type: {type_name}")
            if descriptor.description:
                print(f"  Description: {descriptor.description}")
            print("  Constraints:")
            if descriptor.read_only:
                print("    Read only: true")
            if descriptor.dynamic_typing:
                print("    Dynamic typing: true")
            if descriptor.additional_constraints:
                print(f"    Additional constraints: {descriptor.additional_constraints}")
            for r in descriptor.integer_range:
                print(f"    Min value: {r.from_value}\n    Max value: {r.to_value}\n"
                      f"    Step: {r.step}")
            for r in descriptor.floating_point_range:
                print(f"    Min value: {r.from_value}\n    Max value: {r.to_value}\n"
                      f"    Step: {r.step}")
        return 0

    return _with_client(args, body)


def _dump(args: argparse.Namespace) -> int:
    def body(client: _ParameterClient) -> int:
        names = client.list()
        values = client.get(names) if names else []
        flat = {name: value_to_python(value) for name, value in zip(names, values, strict=True)
                if value.type in _VALUE_FIELDS}
        document = {client.node: {"ros__parameters": _nest(flat)}}
        print(yaml.safe_dump(document, default_flow_style=False, sort_keys=False), end="")
        return 0

    return _with_client(args, body)


def _parameters_from_file(path: Path, node_name: str) -> dict[str, Any]:
    """Flat ``{name: value}`` for ``node_name`` from a params file (``/**`` applies too)."""
    try:
        document = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise cli_error(f"cannot read '{path}': {error.strerror}") from None
    except UnicodeDecodeError:
        raise cli_error(f"cannot read '{path}': not a UTF-8 text file") from None
    except yaml.YAMLError as error:
        where, problem = yaml_problem(error)
        raise cli_error(f"malformed YAML in '{path}'{where}: {problem}") from None
    if not isinstance(document, dict):
        raise cli_error(f"'{path}' is not a params file (expected a mapping of node names)")
    namespace, name = _graph.split_node_name(node_name)
    full = _graph.join_node_name(namespace, name)
    flat: dict[str, Any] = {}
    for key in ("/**", name, full.lstrip("/"), full):
        section = document.get(key)
        if isinstance(section, dict) and isinstance(section.get("ros__parameters"), dict):
            flat.update(_flatten(section["ros__parameters"]))
    if not flat:
        raise cli_error(f"'{path}' has no ros__parameters for '{full}' (nor for '/**')")
    empty = sorted(name for name, value in flat.items() if value is None)
    if empty:  # rcl refuses these in a params file too
        raise cli_error(f"'{path}': parameter {', '.join(map(repr, empty))} has no value "
                        "(null)")
    return flat


def _load(args: argparse.Namespace) -> int:
    flat = _parameters_from_file(Path(args.parameter_file), args.node_name)
    values = {name: python_to_value(value, yaml.safe_dump(value).strip())
              for name, value in flat.items()}

    def body(client: _ParameterClient) -> int:
        failed = 0
        for (name, _), result in zip(values.items(), client.set(values), strict=True):
            if result.successful:
                print(f"Set parameter {name} successful")
            else:
                failed += 1
                print(f"Set parameter {name} failed: {result.reason}")
        if failed:
            raise cli_error(f"{failed} of {len(values)} parameters could not be set")
        return 0

    return _with_client(args, body)
