"""Entry point of the ``nao`` command.

Each verb lives in its own module of this package and exposes
``register(subparsers) -> None``, which adds an ``argparse`` sub-parser whose
``func(args) -> int`` runs the verb and returns the exit code. Errors a user can
cause (bad YAML, unknown type, missing topic) raise :class:`CliError`; ``main``
prints them as one line and exits non-zero, never with a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

VERBS = ("topic", "service", "action", "node", "interface", "param", "bag", "up", "mission")


class CliError(Exception):
    """A user-facing error: printed as one line, exit code 1 (or ``code``)."""

    def __init__(self, message: str, code: int = 1) -> None:
        super().__init__(message)
        self.code = code


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="nao", description="ROS 2 command line for the NAO stack (ros2cli syntax)."
    )
    subparsers = parser.add_subparsers(dest="verb", metavar="VERB")
    subparsers.required = True
    for verb in VERBS:
        try:
            module = importlib.import_module(f"nao_bringup.cli.{verb}")
        except ModuleNotFoundError as error:  # verb not written yet; tests require all VERBS
            if error.name != f"nao_bringup.cli.{verb}":
                raise
            continue
        module.register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    # MuJoCo picks its GL backend at import: offscreen EGL (works on the CPU) unless told otherwise.
    os.environ.setdefault("MUJOCO_GL", "egl")
    # The CLI's own node (and a mission's monitor, a recorder, a player) discovers what the
    # nodes it starts do: this machine only, unless the environment says otherwise.
    from nao_bringup.orchestrator.command import DEFAULT_ENV

    for key, value in DEFAULT_ENV.items():
        os.environ.setdefault(key, value)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = args.func(args)
    except CliError as error:
        print(f"nao {args.verb}: error: {error}", file=sys.stderr)
        return error.code
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `nao topic echo ... | head`: the reader left, as for cat
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # the exit's flush must not fail again
        return 141
    return int(code or 0)


if __name__ == "__main__":
    # Run the importable copy: under ``python -m`` this file is ``__main__``, and its CliError
    # would be a different class from the one the verbs raise (``nao_bringup.cli.main``).
    from nao_bringup.cli.main import main as _main

    sys.exit(_main())
