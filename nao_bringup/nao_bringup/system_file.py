"""System files: the YAML that describes which nodes ``nao up`` starts, and how.

Parsing and validation only, into frozen dataclasses; no processes and no rclpy here
(the orchestrator in :mod:`nao_bringup.orchestrator` runs what this module describes).
The format is documented in ``docs/orchestrator.md``; a commented example is
``nao_bringup/systems/demo.yaml``. Every problem is reported as one
:class:`SystemFileError` line that names the file, the node and the key.
"""

from __future__ import annotations

import difflib
import importlib.resources
import math
import os
import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NoReturn

import yaml

from nao_bringup.yaml_errors import yaml_problem

PACKAGE_URI = "package://"
READY_KINDS = ("topic", "service", "log")
DEFAULT_READY_TIMEOUT = 30.0  # s, from the node's first start
DEFAULT_RESPAWN_DELAY = 0.5  # s, before the first respawn; doubles after each quick death
DEFAULT_RESPAWN_MAX_DELAY = 8.0  # s, cap of the doubling
DEFAULT_SIGTERM_TIMEOUT = 5.0  # s between SIGINT and SIGTERM at shutdown
DEFAULT_SIGKILL_TIMEOUT = 5.0  # s between SIGTERM and SIGKILL at shutdown

_NODE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_NAMESPACE = re.compile(r"(/[A-Za-z_][A-Za-z0-9_]*)*\Z")
_MODULE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*\Z")
_ENV_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


class SystemFileError(ValueError):
    """The system file cannot be read or is invalid; the message is one line."""


@dataclass(frozen=True)
class ReadySpec:
    """When a node counts as ready.

    ``kind`` is ``topic`` (a publisher of the topic appeared in the ROS graph), ``service``
    (a server of the service appeared) or ``log`` (a line of the node's output matched the
    regular expression ``value``). Topic and service names are resolved against the node's
    namespace and name like ROS does (relative, ``~/private`` or ``/absolute``).
    """

    kind: str
    value: str

    def describe(self) -> str:
        return f"log /{self.value}/" if self.kind == "log" else f"{self.kind} {self.value}"


@dataclass(frozen=True)
class NodeSpec:
    """One process of the system. Exactly one of ``module``, ``executable`` or ``cmd`` is set.

    ``parameters`` holds params-file paths (resolved, existing) and inline parameter dicts,
    in file order (later entries win). ``env`` values of ``None`` unset the variable.
    ``use_sim_time`` of ``None`` means "not given here" (the system's value applies).
    Durations are in seconds.
    """

    name: str
    module: str | None = None
    package: str | None = None
    executable: str | None = None
    cmd: tuple[str, ...] = ()
    namespace: str = ""
    parameters: tuple[Path | Mapping[str, Any], ...] = ()
    remappings: tuple[tuple[str, str], ...] = ()
    arguments: tuple[str, ...] = ()
    env: Mapping[str, str | None] = field(default_factory=dict)
    use_sim_time: bool | None = None
    ros_args: bool = True
    respawn: bool = False
    respawn_delay: float = DEFAULT_RESPAWN_DELAY
    respawn_max_delay: float = DEFAULT_RESPAWN_MAX_DELAY
    required: bool = False
    ready: ReadySpec | None = None
    ready_timeout: float = DEFAULT_READY_TIMEOUT
    after: tuple[str, ...] = ()

    @property
    def fully_qualified_name(self) -> str:
        return f"{self.namespace}/{self.name}"


@dataclass(frozen=True)
class SystemSpec:
    """A whole system: global settings plus the nodes in file order.

    ``log_dir`` of ``None`` lets the orchestrator pick a fresh directory per run.
    ``path`` is the file it was read from (``None`` when built from a dict).
    """

    name: str
    nodes: tuple[NodeSpec, ...]
    description: str = ""
    env: Mapping[str, str | None] = field(default_factory=dict)
    use_sim_time: bool | None = None
    log_dir: Path | None = None
    sigterm_timeout: float = DEFAULT_SIGTERM_TIMEOUT
    sigkill_timeout: float = DEFAULT_SIGKILL_TIMEOUT
    path: Path | None = None

    def node(self, name: str) -> NodeSpec:
        for node in self.nodes:
            if node.name == name:
                return node
        raise KeyError(name)


def resolve_ros_name(name: str, namespace: str, node_name: str) -> str:
    """Fully qualified form of a topic or service name as node ``namespace/node_name`` sees it.

    ``/abs`` stays, ``~/x`` becomes ``<ns>/<node>/x``, ``rel`` becomes ``<ns>/rel`` (ROS rules).
    """
    if name.startswith("/"):
        return name
    if name == "~" or name.startswith("~/"):
        return f"{namespace}/{node_name}{name[1:]}".rstrip("/")
    return f"{namespace}/{name}"


def resolve_package_uri(uri: str) -> Path:
    """Path of ``package://<pkg>/<relative path>``.

    Looked up in the Python package ``<pkg>`` (``importlib``, so it works for pip-installed
    and editable packages) and then in ``<prefix>/share/<pkg>/`` of every
    prefix in ``AMENT_PREFIX_PATH`` and ``sys.prefix`` (a colcon or ROS install).

    Raises:
        SystemFileError: malformed URI or no such file.
    """
    rest = uri[len(PACKAGE_URI):] if uri.startswith(PACKAGE_URI) else uri
    package, _, relative = rest.partition("/")
    if not _MODULE.match(package) or not relative:
        raise SystemFileError(f"malformed URI '{uri}' (expected package://<package>/<path>)")
    candidates = [directory / relative for directory in _package_dirs(package)]
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    for prefix in [*prefixes, sys.prefix]:
        candidates.append(Path(prefix) / "share" / package / relative)
    for candidate in candidates:
        if candidate.exists():
            return candidate
    raise SystemFileError(f"'{uri}' not found (looked in the Python package '{package}' "
                          f"and share/{package} of the install prefixes)")


def _package_dirs(package: str) -> list[Path]:
    """Folder of the importable Python package ``package`` (empty when there is none)."""
    try:
        files = importlib.resources.files(package)
    except (ModuleNotFoundError, TypeError, ValueError):
        return []
    return [files] if isinstance(files, Path) else []


_SYSTEM_NAME = re.compile(r"^[A-Za-z0-9_-][A-Za-z0-9_.-]*$")


def resolve_system_path(name: str) -> Path:
    """Path of the system file a user named: a path, a ``package://`` URI, or the bare name
    of a system shipped in ``nao_bringup/systems/`` (``demo`` means ``demo.yaml``)."""
    if name.startswith(PACKAGE_URI):
        return resolve_package_uri(name)
    path = Path(name).expanduser()
    if path.exists() or os.sep in name or name.endswith((".yaml", ".yml")):
        return path
    shipped = sorted(p.stem for p in importlib.resources.files("nao_bringup").joinpath(
        "systems").iterdir() if p.name.endswith(".yaml"))
    if name not in shipped:
        raise SystemFileError(f"unknown system '{name}' (not a file here, nor a shipped "
                              f"system: {', '.join(shipped)})")
    return resolve_package_uri(f"{PACKAGE_URI}nao_bringup/systems/{name}.yaml")


class SystemFileLoader(yaml.SafeLoader):
    """YAML 1.1 (PyYAML's) plus YAML 1.2's exponent floats without a dot (``1e-3``), which rcl
    reads as numbers too: PyYAML alone makes them strings, so ``gains: [0.5, 1e-3]`` was refused
    as a mixed list and a lone ``tol: 1e-3`` worked only by being written back unquoted."""


SystemFileLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


def load_system_file(path: str | os.PathLike[str]) -> SystemSpec:
    """Read and validate a system file (see :func:`resolve_system_path` for names).

    Raises:
        SystemFileError: unreadable file, YAML syntax error or invalid content.
    """
    file = resolve_system_path(os.fspath(path))
    try:
        text = file.read_text(encoding="utf-8")
    except OSError as error:
        raise SystemFileError(f"cannot read system file '{file}': {error.strerror}") from None
    except UnicodeDecodeError:
        raise SystemFileError(f"cannot read system file '{file}': not a UTF-8 text file"
                              ) from None
    try:
        data = yaml.load(text, Loader=SystemFileLoader)
    except yaml.YAMLError as error:
        where, problem = yaml_problem(error)
        raise SystemFileError(f"{file}{where}: invalid YAML: {problem}") from None
    return parse_system(data, base_dir=file.parent, source=str(file), path=file)


def parse_system(data: Any, base_dir: Path, source: str = "<system>",
                 path: Path | None = None) -> SystemSpec:
    """Validate the loaded YAML ``data`` of a system file.

    Relative params-file paths are resolved against ``base_dir`` (the system file's folder);
    a relative ``log_dir`` against the current directory. ``source`` prefixes error messages.

    Raises:
        SystemFileError: the first problem found.
    """
    v = _Validator(source)
    top = v.mapping(data, "the file")
    v.keys(top, "the file", required=("nodes",),
           optional=("name", "description", "env", "use_sim_time", "log_dir",
                     "sigterm_timeout", "sigkill_timeout"))
    default_name = path.stem if path is not None else "system"
    name = v.string(top.get("name", default_name), "name")
    if not _SYSTEM_NAME.match(name):  # it names the default log folder
        v.fail("name", f"'{name}' must be letters, digits, '_', '-' or '.', not starting with "
                       "'.' (it names the log folder)")
    log_dir = top.get("log_dir")
    nodes_data = top["nodes"]
    if not isinstance(nodes_data, list) or not nodes_data:
        v.fail("nodes", "must be a non-empty list of nodes")
    nodes: list[NodeSpec] = []
    for index, node_data in enumerate(nodes_data):
        nodes.append(_parse_node(v, node_data, index, nodes, base_dir))
    return SystemSpec(
        name=name,
        nodes=tuple(nodes),
        description=v.string(top.get("description", ""), "description", allow_empty=True),
        env=v.env(top.get("env", {}), "env"),
        use_sim_time=v.optional_bool(top.get("use_sim_time"), "use_sim_time"),
        log_dir=None if log_dir is None else Path(v.string(log_dir, "log_dir")).expanduser(),
        sigterm_timeout=v.number(top.get("sigterm_timeout", DEFAULT_SIGTERM_TIMEOUT),
                                 "sigterm_timeout", minimum=0.0),
        sigkill_timeout=v.number(top.get("sigkill_timeout", DEFAULT_SIGKILL_TIMEOUT),
                                 "sigkill_timeout", minimum=0.0),
        path=path,
    )


_NODE_KEYS = ("name", "module", "package", "executable", "cmd", "namespace", "parameters",
              "remappings", "arguments", "env", "use_sim_time", "ros_args", "respawn",
              "respawn_delay", "respawn_max_delay", "required", "ready", "ready_timeout",
              "after")


def _parse_node(v: _Validator, data: Any, index: int, earlier: list[NodeSpec],
                base_dir: Path) -> NodeSpec:
    where = f"nodes[{index}]"
    node = v.mapping(data, where)
    if isinstance(node.get("name"), str):
        where = f"{where} ({node['name']})"
    v.keys(node, where, required=("name",), optional=_NODE_KEYS[1:])
    name = v.string(node["name"], f"{where}: name")
    if not _NODE_NAME.match(name):
        v.fail(f"{where}: name", f"'{name}' is not a valid ROS node name "
               "(letters, digits and '_', not starting with a digit)")
    if any(other.name == name for other in earlier):
        v.fail(f"{where}: name", f"duplicate node name '{name}'")

    module = node.get("module")
    package = node.get("package")
    executable = node.get("executable")
    cmd = node.get("cmd")
    if (package is None) != (executable is None):
        v.fail(where, "'package' and 'executable' go together")
    given = [key for key in ("module", "executable", "cmd") if node.get(key) is not None]
    if len(given) != 1:
        v.fail(where, "give exactly one of 'module', 'package' + 'executable' or 'cmd'"
               + (f" (got {', '.join(given)})" if given else ""))
    if module is not None:
        module = v.string(module, f"{where}: module")
        if not _MODULE.match(module):
            v.fail(f"{where}: module", f"'{module}' is not a Python module name")
    if package is not None:
        package = v.string(package, f"{where}: package")
        executable = v.string(executable, f"{where}: executable")
    cmd_tuple = () if cmd is None else v.string_list(cmd, f"{where}: cmd", non_empty=True,
                                                     scalars=True)  # as `arguments`

    namespace = v.string(node.get("namespace", ""), f"{where}: namespace", allow_empty=True)
    namespace = namespace.rstrip("/")
    if namespace and not namespace.startswith("/"):
        namespace = "/" + namespace
    if not _NAMESPACE.match(namespace):
        v.fail(f"{where}: namespace", f"'{namespace}' is not a valid ROS namespace")

    after = v.string_list(node.get("after", []), f"{where}: after")
    known = {other.name for other in earlier}
    for dependency in after:
        if dependency not in known:
            v.fail(f"{where}: after", f"'{dependency}' is not a node listed before '{name}'")

    respawn = v.boolean(node.get("respawn", False), f"{where}: respawn")
    required = v.boolean(node.get("required", False), f"{where}: required")
    if respawn and required:
        v.fail(where, "'respawn' and 'required' exclude each other")
    respawn_delay = v.number(node.get("respawn_delay", DEFAULT_RESPAWN_DELAY),
                             f"{where}: respawn_delay", minimum=0.0)
    respawn_max_delay = v.number(node.get("respawn_max_delay",
                                          max(DEFAULT_RESPAWN_MAX_DELAY, respawn_delay)),
                                 f"{where}: respawn_max_delay", minimum=respawn_delay)
    return NodeSpec(
        name=name,
        module=module,
        package=package,
        executable=executable,
        cmd=cmd_tuple,
        namespace=namespace,
        parameters=_parse_parameters(v, node.get("parameters", []), where, base_dir),
        remappings=_parse_remappings(v, node.get("remappings", {}), where),
        arguments=v.string_list(node.get("arguments", []), f"{where}: arguments",
                                scalars=True),
        env=v.env(node.get("env", {}), f"{where}: env"),
        use_sim_time=v.optional_bool(node.get("use_sim_time"), f"{where}: use_sim_time"),
        ros_args=v.boolean(node.get("ros_args", True), f"{where}: ros_args"),
        respawn=respawn,
        respawn_delay=respawn_delay,
        respawn_max_delay=respawn_max_delay,
        required=required,
        ready=_parse_ready(v, node.get("ready"), where),
        ready_timeout=v.number(node.get("ready_timeout", DEFAULT_READY_TIMEOUT),
                               f"{where}: ready_timeout", minimum=0.0, exclusive=True),
        after=after,
    )


def _parse_parameters(v: _Validator, data: Any, where: str,
                      base_dir: Path) -> tuple[Path | Mapping[str, Any], ...]:
    key = f"{where}: parameters"
    if not isinstance(data, list):
        v.fail(key, "must be a list of params-file paths and/or parameter mappings")
    entries: list[Path | Mapping[str, Any]] = []
    for item in data:
        if isinstance(item, str) and item:
            entries.append(_resolve_params_file(v, item, key, base_dir))
        elif isinstance(item, Mapping):
            bad = [name for name in item if not isinstance(name, str) or not name]
            if bad:
                v.fail(key, f"parameter names must be non-empty strings (got {bad[0]!r})")
            for name, value in _flat_items(item):
                if problem := _parameter_value_problem(value):
                    v.fail(key, f"{name}: {problem}")
            entries.append(dict(item))
        else:
            v.fail(key, f"entries must be file paths or mappings, not {_type_name(item)}")
    return tuple(entries)


def _flat_items(mapping: Mapping, prefix: str = "") -> list[tuple[str, Any]]:
    """(dotted name, value) of a nested parameter mapping."""
    items = []
    for name, value in mapping.items():
        if isinstance(value, Mapping):
            items += _flat_items(value, f"{prefix}{name}.")
        else:
            items.append((f"{prefix}{name}", value))
    return items


def _parameter_value_problem(value: Any) -> str:
    """Why rcl would refuse ``value`` as a parameter (empty: it takes it): a ROS parameter is a
    bool, int, float, string or a non-empty list of one of those (ints and floats may mix:
    they are written as floats)."""
    if value is None:
        return "null is not a parameter value (give a value, or leave the parameter out)"
    if isinstance(value, list):
        if not value:
            return "an empty list has no type (give at least one element)"
        kinds = {"number" if isinstance(v, int | float) and not isinstance(v, bool)
                 else type(v).__name__ for v in value}
        if len(kinds) > 1 or not kinds <= {"number", "bool", "str"}:
            return f"list elements must all be bools, numbers or strings (got {sorted(kinds)})"
    elif not isinstance(value, bool | int | float | str):
        return f"not a parameter value ({_type_name(value)})"
    return ""


def _resolve_params_file(v: _Validator, item: str, key: str, base_dir: Path) -> Path:
    if item.startswith(PACKAGE_URI):
        try:
            return resolve_package_uri(item)
        except SystemFileError as error:
            v.fail(key, str(error))
    path = Path(item).expanduser()
    if not path.is_absolute():
        path = base_dir / path
    if not path.is_file():
        v.fail(key, f"params file '{item}' not found (looked for {path})")
    return path


def _parse_remappings(v: _Validator, data: Any, where: str) -> tuple[tuple[str, str], ...]:
    key = f"{where}: remappings"
    mapping = v.mapping(data, key)
    pairs = []
    for source, target in mapping.items():
        if not isinstance(source, str) or not isinstance(target, str) or not source or not target:
            v.fail(key, "must map names to names ({from: to}, both non-empty strings)")
        pairs.append((source, target))
    return tuple(pairs)


def _parse_ready(v: _Validator, data: Any, where: str) -> ReadySpec | None:
    key = f"{where}: ready"
    if data is None:
        return None
    mapping = v.mapping(data, key)
    if len(mapping) != 1:
        v.fail(key, f"must have exactly one of {', '.join(READY_KINDS)}")
    kind, value = next(iter(mapping.items()))
    v.keys(mapping, key, required=(), optional=READY_KINDS)
    value = v.string(value, f"{key}: {kind}")
    if kind == "log":
        try:
            re.compile(value)
        except re.error as error:
            v.fail(f"{key}: log", f"invalid regular expression: {error}")
    return ReadySpec(kind=kind, value=value)


def _type_name(value: Any) -> str:
    names = {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
             list: "a list", dict: "a mapping", type(None): "null"}
    return names.get(type(value), type(value).__name__)


class _Validator:
    """Type checks that raise :class:`SystemFileError` with ``<source>: <key>: <problem>``."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, problem: str) -> NoReturn:
        raise SystemFileError(f"{self.source}: {key}: {problem}")

    def mapping(self, value: Any, key: str) -> Mapping[Any, Any]:
        if not isinstance(value, Mapping):
            self.fail(key, f"must be a mapping, not {_type_name(value)}")
        return value

    def keys(self, mapping: Mapping[Any, Any], key: str, required: tuple[str, ...],
             optional: tuple[str, ...]) -> None:
        allowed = (*required, *optional)
        for name in mapping:
            if name not in allowed:
                close = difflib.get_close_matches(str(name), allowed, n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                self.fail(key, f"unknown key '{name}'{hint}")
        for name in required:
            if name not in mapping:
                self.fail(key, f"missing required key '{name}'")

    def string(self, value: Any, key: str, allow_empty: bool = False) -> str:
        if not isinstance(value, str) or (not value and not allow_empty):
            self.fail(key, f"must be a non-empty string, not {_type_name(value)}"
                      if not isinstance(value, str) else "must not be empty")
        return value

    def boolean(self, value: Any, key: str) -> bool:
        if not isinstance(value, bool):
            self.fail(key, f"must be true or false, not {_type_name(value)}")
        return value

    def optional_bool(self, value: Any, key: str) -> bool | None:
        return None if value is None else self.boolean(value, key)

    def number(self, value: Any, key: str, minimum: float, exclusive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.fail(key, f"must be a number (seconds), not {_type_name(value)}")
        if not math.isfinite(value):
            self.fail(key, f"must be a finite number (seconds), not {value}")
        if value < minimum or (exclusive and value == minimum):
            relation = ">" if exclusive else ">="
            self.fail(key, f"must be {relation} {minimum:g} (got {value})")
        return float(value)

    def string_list(self, value: Any, key: str, non_empty: bool = False,
                    scalars: bool = False) -> tuple[str, ...]:
        if not isinstance(value, list) or (non_empty and not value):
            self.fail(key, "must be a non-empty list of strings" if non_empty
                      else f"must be a list, not {_type_name(value)}")
        items = []
        for item in value:
            if scalars and isinstance(item, int | float) and not isinstance(item, bool):
                item = str(item)
            if not isinstance(item, str):
                self.fail(key, f"entries must be strings, not {_type_name(item)}")
            items.append(item)
        return tuple(items)

    def env(self, value: Any, key: str) -> dict[str, str | None]:
        mapping = self.mapping(value, key)
        env: dict[str, str | None] = {}
        for name, item in mapping.items():
            if not isinstance(name, str) or not _ENV_NAME.match(name):
                self.fail(key, f"'{name}' is not a valid environment variable name")
            if item is None or isinstance(item, str):
                env[name] = item
            elif isinstance(item, int | float) and not isinstance(item, bool):
                env[name] = str(item)
            else:
                self.fail(f"{key}: {name}", "must be a string, a number or null (unset), "
                          f"not {_type_name(item)}")
        return env
