"""One child process of the orchestrator: started in its own session (so it is the leader of
its own process group and a terminal's Ctrl-C does not reach it behind our back), signalled
as a group (so grandchildren go too), with stdout+stderr copied line by line to its log file
and the console.
"""

from __future__ import annotations

import os
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Mapping
from pathlib import Path

from nao_bringup.orchestrator.console import Console


def group_members(pgid: int) -> list[int]:
    """Pids of the live (non-zombie) processes whose process group is ``pgid`` (Linux /proc)."""
    members = []
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            with open(f"/proc/{entry.name}/stat", "rb") as stat:
                fields = stat.read().rsplit(b")", 1)[1].split()
        except (OSError, IndexError):
            continue  # gone meanwhile
        state, pgrp = fields[0], int(fields[2])
        if pgrp == pgid and state not in (b"Z", b"X"):
            members.append(int(entry.name))
    return members


class ManagedProcess:
    """A started-once child process; a respawn creates a new instance.

    Args:
        name: node name, used as the console prefix.
        argv, env: what to run.
        log_path: file that receives the child's raw output (appended).
        console: where prefixed output lines go.
        on_line: called from the reader thread with each output line (no newline).
    """

    def __init__(self, name: str, argv: list[str], env: Mapping[str, str], log_path: Path,
                 console: Console, on_line: Callable[[str], None] | None = None) -> None:
        self.name = name
        self.argv = argv
        self.env = dict(env)
        self.log_path = log_path
        self.console = console
        self.on_line = on_line
        self.started_at = 0.0  # time.monotonic() at start
        self.exit_reported = False
        self._popen: subprocess.Popen[bytes] | None = None
        self._reader: threading.Thread | None = None

    @property
    def pid(self) -> int:
        assert self._popen is not None, "not started"
        return self._popen.pid

    def start(self) -> int:
        """Start the child and its output reader; return its pid.

        Raises:
            OSError: the program cannot be executed (not found, not executable).
        """
        self._popen = subprocess.Popen(
            self.argv, env=self.env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, start_new_session=True, close_fds=True)
        self.started_at = time.monotonic()
        self._reader = threading.Thread(target=self._copy_output, name=f"output-{self.name}",
                                        daemon=True)
        self._reader.start()
        return self._popen.pid

    def _copy_output(self) -> None:
        assert self._popen is not None and self._popen.stdout is not None
        with self.log_path.open("ab", buffering=0) as log:
            # at most 64 KiB a line: output without newlines is not held in memory whole
            for raw in iter(lambda: self._popen.stdout.readline(65536), b""):
                log.write(raw)
                line = raw.decode("utf-8", errors="replace").rstrip("\r\n")
                self.console.node_line(self.name, line)
                if self.on_line is not None:
                    self.on_line(line)
        self._popen.stdout.close()

    def poll(self) -> int | None:
        """Exit code of the leader (negative: killed by that signal), ``None`` while running."""
        return None if self._popen is None else self._popen.poll()

    @property
    def returncode(self) -> int | None:
        return self.poll()

    def running(self) -> bool:
        return self.poll() is None

    def group_alive(self) -> bool:
        """Whether the leader or anything else in its process group still runs."""
        if self._popen is None:
            return False
        return self.running() or bool(group_members(self._popen.pid))

    def signal_group(self, signum: int) -> None:
        """Send ``signum`` to the child's whole process group (no-op once it is gone)."""
        if self._popen is None:
            return
        try:
            os.killpg(self._popen.pid, signum)
        except (ProcessLookupError, PermissionError):
            pass

    def kill_leftovers(self) -> None:
        """SIGKILL whatever is left in the group after the leader exited (orphaned helpers)."""
        if self._popen is not None and not self.running() and group_members(self._popen.pid):
            self.signal_group(signal.SIGKILL)

    def join_output(self, timeout: float) -> None:
        """Wait (at most ``timeout`` s) until the reader has copied all output."""
        if self._reader is not None:
            self._reader.join(timeout)
