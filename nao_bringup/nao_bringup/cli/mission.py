"""``nao mission [MISSION] [--world W] [--duration S] [-o RUNS]``: run a scripted mission.

MISSION is a mission file or the name of a shipped one (default: ``default``, which stands,
walks a 2 m course with a turn and stands again; ``stand`` only stands; ``office`` plans and
walks through a doorway of the office and across the room). The run folder (bag,
logs, scene.png, path.png and zmp_com.png for walks, report.md) is printed at the end; the exit
code is 0 only when every step succeeded without a fall.
"""

from __future__ import annotations

import argparse
import dataclasses
import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager

from nao_bringup.cli import _graph


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("mission", help="run a scripted mission",
                                   description=__doc__.split("\n\n")[0])
    parser.add_argument("mission", nargs="?", default="default",
                        help="mission file or shipped mission name (default: default)")
    parser.add_argument("--world", help="override the mission's world")
    parser.add_argument("--duration", type=_graph.positive_number,
                        help="override the duration [s of sim time] of a mission without steps")
    parser.add_argument("-o", "--output", default="runs",
                        help="folder for the run folders (default: runs)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from nao_bringup.cli.main import CliError
    from nao_bringup.mission_file import MissionError, load_mission
    from nao_bringup.orchestrator.mission import run_mission
    from nao_bringup.system_file import SystemFileError

    try:
        mission = load_mission(args.mission)
        if args.world:
            mission = dataclasses.replace(mission, world=args.world)
        if args.duration is not None:
            if mission.steps:
                raise CliError(f"--duration applies to missions without steps; mission "
                               f"'{mission.name}' has {len(mission.steps)} (edit its steps)")
            mission = dataclasses.replace(mission, duration=args.duration)
        with _terminate_as_interrupt():
            summary = run_mission(mission, args.output)
    except (MissionError, SystemFileError) as error:
        raise CliError(str(error)) from None
    print(f"[mission] {'success' if summary.success else 'FAILED'}: sim time "
          f"{summary.sim_time:.2f} s, real-time factor {summary.real_time_factor:.2f}, "
          f"fallen: {'yes' if summary.fallen else 'no'}"
          + (f", obstacle contacts: {', '.join(c.pair for c in summary.contacts)}"
             if summary.contacts else "")
          + (f", error: {summary.error}" if summary.error else ""))
    print(summary.run_dir.resolve())
    sys.stdout.flush()
    return 0 if summary.success else 1


@contextmanager
def _terminate_as_interrupt() -> Iterator[None]:
    """SIGTERM (``timeout``, CI, ``kill``) and SIGHUP (the terminal closed) stop a mission as
    Ctrl-C does: the runner's clean-up stops every node. The nodes run in sessions of their
    own, so without it they outlived a terminated mission. Later signals do nothing (the
    clean-up is running)."""
    def interrupt(_signum, _frame) -> None:
        for signum in (signal.SIGTERM, signal.SIGHUP):
            signal.signal(signum, lambda *_: None)
        raise KeyboardInterrupt

    previous = {signum: signal.signal(signum, interrupt)
                for signum in (signal.SIGTERM, signal.SIGHUP)}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
