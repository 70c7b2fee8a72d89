"""Turn a :class:`~nao_bringup.system_file.NodeSpec` into the argv and environment of its
process, the way ``ros2 run`` / ``launch_ros`` would start it.

No rclpy: this is plain string building plus executable lookup.
"""

from __future__ import annotations

import difflib
import importlib.util
import os
import pkgutil
import re
import shlex
import sys
import sysconfig
from collections.abc import Mapping
from importlib import metadata
from pathlib import Path

import yaml

from nao_bringup.system_file import NodeSpec, SystemSpec

#: Environment every child gets unless the caller's environment or the system file sets it.
DEFAULT_ENV = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


class CommandError(RuntimeError):
    """The node's executable cannot be found."""


def _normalize(distribution: str) -> str:
    return re.sub(r"[-_.]+", "-", distribution).lower()


def resolve_executable(package: str, executable: str) -> list[str]:
    """argv prefix that runs ``executable`` of ``package`` (like ``ros2 run``).

    Looks in ``<prefix>/lib/<package>/<executable>`` for the prefixes of
    ``AMENT_PREFIX_PATH`` and ``sys.prefix`` (colcon/ament installs), then in the
    ``console_scripts`` entry points of the installed distribution named ``package``
    (pip installs), which run with this interpreter.

    Raises:
        CommandError: neither exists.
    """
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    for prefix in [*prefixes, sys.prefix]:
        candidate = Path(prefix) / "lib" / package / executable
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return [str(candidate)]
    for entry in metadata.entry_points(group="console_scripts"):
        if entry.name != executable or entry.dist is None:
            continue
        if _normalize(entry.dist.name) != _normalize(package):
            continue
        script = Path(sysconfig.get_path("scripts")) / executable
        if script.is_file() and os.access(script, os.X_OK):
            return [str(script)]
        return [sys.executable, "-c",
                f"import sys, {entry.module} as m; sys.exit(m.{entry.attr}())"]
    raise CommandError(f"executable '{executable}' not found in package '{package}' "
                       "(no lib/<package>/<executable> and no console_scripts entry point)")


def params_file_text(parameters: Mapping[str, object]) -> str:
    """ROS params-file YAML for inline parameters, applying to every node of the process.

    A list mixing ints and floats (``[0.5, 1]``) is written as floats: rcl refuses mixed
    sequences when it parses the file, which would stop the node before it starts."""
    def uniform(value: object) -> object:
        if isinstance(value, dict):
            return {k: uniform(v) for k, v in value.items()}
        if isinstance(value, list):
            numbers = [v for v in value if isinstance(v, (int, float)) and not isinstance(v, bool)]
            if len(numbers) == len(value) and any(isinstance(v, float) for v in numbers):
                return [float(v) for v in value]
            return [uniform(v) for v in value]
        if isinstance(value, str):
            return _Quoted(value)
        return value
    return yaml.dump({"/**": {"ros__parameters": uniform(dict(parameters))}},
                     Dumper=_ParamsDumper, sort_keys=False)


class _Quoted(str):
    """A string parameter value, written single-quoted: rcl types a plain scalar itself, so
    ``y``/``n`` became booleans and ``1e3``/``nan``/``inf`` doubles (quoted, it is a string)."""


class _ParamsDumper(yaml.SafeDumper):
    pass


_ParamsDumper.add_representer(
    _Quoted, lambda dumper, value: dumper.represent_scalar("tag:yaml.org,2002:str", str(value),
                                                           style="'"))


def ros_arguments(node: NodeSpec, params_files: list[Path], use_sim_time: bool | None) -> list[str]:
    """``--ros-args`` part of the command line: node name, namespace, params files (in
    order), remappings, then ``use_sim_time`` (last, so it wins over the files)."""
    args = ["--ros-args", "-r", f"__node:={node.name}"]
    if node.namespace:
        args += ["-r", f"__ns:={node.namespace}"]
    for path in params_files:
        args += ["--params-file", str(path)]
    for source, target in node.remappings:
        args += ["-r", f"{source}:={target}"]
    if use_sim_time is not None:
        args += ["-p", f"use_sim_time:={'true' if use_sim_time else 'false'}"]
    return args


def write_params_files(node: NodeSpec, directory: Path, write: bool = True) -> list[Path]:
    """Params files of ``node`` in order; inline dicts are written to
    ``<directory>/<node>_<index>.yaml`` (kept with the logs so a run can be inspected).
    ``write=False`` only computes the paths."""
    files: list[Path] = []
    for index, entry in enumerate(node.parameters):
        if isinstance(entry, Path):
            files.append(entry)
            continue
        path = directory / f"{node.name}_{index}.yaml"
        if write:
            directory.mkdir(parents=True, exist_ok=True)
            path.write_text(params_file_text(entry), encoding="utf-8")
        files.append(path)
    return files


def build_argv(node: NodeSpec, system: SystemSpec, params_dir: Path,
               write: bool = True) -> list[str]:
    """Full argv of ``node``: program, ``arguments``, then the ``--ros-args`` block
    (omitted when the node sets ``ros_args: false``). Inline parameters are written to
    ``params_dir`` (see :func:`write_params_files`).

    Raises:
        CommandError: the executable of a ``package`` + ``executable`` node is not found, or
            the ``module`` of a node is not importable here (when neither the system nor
            the node sets PYTHONPATH, the node's ``python -m`` sees this interpreter's
            modules).
    """
    if node.module is not None:
        if "PYTHONPATH" not in system.env and "PYTHONPATH" not in node.env:
            check_module(node.module)
        program = [sys.executable, "-m", node.module]
    elif node.executable is not None:
        program = resolve_executable(node.package or "", node.executable)
    else:
        program = list(node.cmd)
    argv = [*program, *node.arguments]
    if node.ros_args:
        use_sim_time = node.use_sim_time if node.use_sim_time is not None else system.use_sim_time
        argv += ros_arguments(node, write_params_files(node, params_dir, write), use_sim_time)
    return argv


def check_module(module: str) -> None:
    """Raise CommandError when ``python -m module`` would find no module (a typo in a
    system file), with the nearest names of its package as a hint."""
    try:
        found = importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):  # a parent package that does not exist
        found = False
    if found:
        return
    parent, _, leaf = module.rpartition(".")
    names: list[str] = []
    try:
        spec = importlib.util.find_spec(parent) if parent else None
        if spec is not None and spec.submodule_search_locations:
            names = [m.name for m in pkgutil.iter_modules(spec.submodule_search_locations)]
    except (ImportError, ValueError):
        pass
    close = difflib.get_close_matches(leaf, names, n=1)
    hint = f" (did you mean '{parent}.{close[0]}'?)" if close else ""
    raise CommandError(f"no module named '{module}'{hint}")


def build_env(system: SystemSpec, log_dir: Path, node: NodeSpec | None = None,
              base: Mapping[str, str] | None = None) -> dict[str, str]:
    """Environment of ``node``'s process (without ``node``: the system-wide part).

    Starts from ``base`` (default: this process's environment), adds :data:`DEFAULT_ENV`
    where unset, ``PYTHONUNBUFFERED=1`` (so Python output reaches the log line by line) and
    ``ROS_LOG_DIR=<log_dir>`` (rcl's own log files go next to ours, like launch), then the
    system's ``env`` and the node's ``env`` (``null`` values unset a variable).
    """
    env = dict(os.environ if base is None else base)
    for key, value in DEFAULT_ENV.items():
        env.setdefault(key, value)
    env["PYTHONUNBUFFERED"] = "1"
    env["ROS_LOG_DIR"] = str(log_dir)
    for overrides in (system.env, node.env if node is not None else {}):
        for key, value in overrides.items():
            if value is None:
                env.pop(key, None)
            else:
                env[key] = value
    return env


def describe_argv(argv: list[str]) -> str:
    """Shell-like one-line rendering of ``argv`` for messages."""
    return " ".join(shlex.quote(part) for part in argv)
