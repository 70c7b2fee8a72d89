"""Whether a bag file is still being recorded: the recorder holds an exclusive ``flock`` on
its open ``.mcap`` (Linux: per open file, released by the kernel when the recorder exits or is
killed), and readers test for it.

``nao bag reindex`` on a bag whose recorder still ran renamed the file under the recorder,
rewrote it and deleted the original that the recorder went on writing to: everything recorded
after that was lost, and the recorder's closing ``metadata.yaml`` counted messages the file did
not have (a user's trial). The reader's "no metadata.yaml" error also said the recorder had
died.
"""

from __future__ import annotations

import fcntl
from pathlib import Path
from typing import BinaryIO


def hold(file: BinaryIO) -> None:
    """Mark the file behind ``file`` (any open handle of it) as being recorded until that
    handle is closed."""
    fcntl.flock(file.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)


def being_recorded(path: Path) -> bool:
    """True if a recorder has ``path`` open (an unreadable file counts as not recorded)."""
    try:
        with path.open("rb") as file:
            try:
                fcntl.flock(file.fileno(), fcntl.LOCK_SH | fcntl.LOCK_NB)
            except BlockingIOError:
                return True
            fcntl.flock(file.fileno(), fcntl.LOCK_UN)
    except OSError:
        return False
    return False
