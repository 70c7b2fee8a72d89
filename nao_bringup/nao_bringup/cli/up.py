"""``nao up SYSTEM``: start a system file's nodes and supervise them until Ctrl-C.

``SYSTEM`` is a path, a ``package://pkg/path.yaml`` URI, or the name of a system shipped in
``nao_bringup/systems`` (``nao up demo``). Exit code 0 after a requested stop (SIGINT or
SIGTERM), 1 if the file is invalid, the system failed to come up, or a required node died.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from typing import TYPE_CHECKING

from nao_bringup.cli._graph import non_negative_number

if TYPE_CHECKING:
    from nao_bringup.system_file import SystemSpec


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "up", help="start a system (our launch)",
        description="Start every node of a system file as its own process, wait until they "
                    "are ready, and supervise them until SIGINT/SIGTERM.")
    parser.add_argument("system", help="system file, package:// URI or shipped system name")
    parser.add_argument("--log-dir", help="directory for <node>.log files "
                        "(default: the file's log_dir, else ~/.ros/log/nao_up/<name>_<time>)")
    parser.add_argument("--sigterm-timeout", type=non_negative_number, metavar="SEC",
                        help="seconds from SIGINT to SIGTERM at shutdown (default: file or 5)")
    parser.add_argument("--sigkill-timeout", type=non_negative_number, metavar="SEC",
                        help="seconds from SIGTERM to SIGKILL at shutdown (default: file or 5)")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="do not echo node output (it still goes to the log files)")
    parser.add_argument("--dry-run", action="store_true",
                        help="validate the file and print each node's command line; start nothing")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from nao_bringup.cli.main import CliError
    from nao_bringup.system_file import SystemFileError, load_system_file

    try:
        spec = load_system_file(args.system)
    except SystemFileError as error:
        raise CliError(str(error)) from None
    if args.dry_run:
        return _dry_run(spec, args)

    from nao_bringup.orchestrator import OrchestratorError, System

    system = System(spec, log_dir=args.log_dir, echo_nodes=not args.quiet,
                    sigterm_timeout=args.sigterm_timeout, sigkill_timeout=args.sigkill_timeout)
    try:
        code = system.run()
    except OrchestratorError as error:
        raise CliError(str(error)) from None
    if system.failure is not None:
        raise CliError(system.failure, code=code)
    return code


def _dry_run(spec: SystemSpec, args: argparse.Namespace) -> int:
    from pathlib import Path

    from nao_bringup.cli.main import CliError
    from nao_bringup.orchestrator.command import CommandError, build_argv, describe_argv
    from nao_bringup.orchestrator.system import OrchestratorError, default_log_dir, ready_name

    log_dir = Path(args.log_dir) if args.log_dir else default_log_dir(spec)
    print(f"system '{spec.name}' ({len(spec.nodes)} nodes), log files in {log_dir}")
    for node in spec.nodes:
        try:
            argv = build_argv(node, spec, log_dir / "params", write=False)
        except CommandError as error:
            raise CliError(f"node '{node.name}': {error}") from None
        if node.ready is not None and node.ready.kind in ("topic", "service"):
            try:
                ready_name(node)  # as a real start checks it
            except OrchestratorError as error:
                raise CliError(str(error)) from None
        extras = {**spec.env, **node.env}
        env = " ".join(f"{k}={shlex.quote(v) if v is not None else '<unset>'}"
                       for k, v in extras.items())
        print(f"[{node.name}] {env + ' ' if env else ''}{describe_argv(argv)}")
    sys.stdout.flush()
    return 0
