"""Open and summarize bags with ``rosbags.rosbag2.Reader`` (an implementation independent of
:mod:`nao_bringup.bag.writer`), turning every failure into a one-line :class:`BagError`.

A bag is a directory with ``metadata.yaml`` (or a bare ``.mcap`` file). A directory that has
``.mcap`` files but no ``metadata.yaml`` is what a killed recorder leaves; the error says to
run ``nao bag reindex``.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from rosbags.interfaces import Connection, Qos
from rosbags.rosbag2 import Reader, ReaderError

from nao_bringup.bag import recording_lock
from nao_bringup.bag.metadata import METADATA_FILE


class BagError(RuntimeError):
    """The bag is missing, incomplete or unreadable (message fit for one line)."""


def resolve_bag(path: str | Path) -> Path:
    """Check that ``path`` is something the reader can open and return it as a ``Path``."""
    path = Path(path)
    if not path.exists():
        raise BagError(f"bag '{path}' does not exist")
    if path.is_file():
        if path.suffix != ".mcap":
            raise BagError(f"'{path}' is not a bag (a directory or an .mcap file)")
        if recording_lock.being_recorded(path):
            raise BagError(f"'{path}' is still being recorded: it is complete when the "
                           "recorder stops")
        return path
    if not (path / METADATA_FILE).is_file():
        files = sorted(path.glob("*.mcap"))
        if any(recording_lock.being_recorded(f) for f in files):
            raise BagError(f"bag '{path}' is still being recorded: its {METADATA_FILE} is "
                           "written when the recorder stops")
        if files:
            raise BagError(f"bag '{path}' has no {METADATA_FILE} (the recorder did not close "
                           f"it): run 'nao bag reindex {path}'")
        raise BagError(f"'{path}' is not a bag (no {METADATA_FILE}, no .mcap file)")
    return path


@contextmanager
def open_bag(path: str | Path) -> Iterator[Reader]:
    """An open rosbags ``Reader`` of the bag at ``path``.

    Raises:
        BagError: missing, incomplete or corrupt bag.
    """
    path = resolve_bag(path)
    try:
        reader = Reader(path)
        reader.open()
    except Exception as error:  # rosbags raises ReaderError, KeyError, struct/YAML errors...
        detail = _first_line(error)
        if not isinstance(error, (ReaderError, OSError)):
            detail = f"{type(error).__name__} {detail}".strip()
        hint = ""
        if path.is_dir() and not any(path.glob("*.mcap")):  # metadata.yaml only
            hint = "; the directory has no .mcap file"
        elif path.is_dir() and not isinstance(error, OSError):  # a damaged file or metadata
            hint = f"; `nao bag reindex {path}` rewrites it from the readable records"
        raise BagError(f"cannot read bag '{path}': {detail}{hint}") from None
    try:
        yield reader
    finally:
        reader.close()


def _first_line(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else ""


def iter_messages(reader: Reader, **selection) -> Iterator[tuple]:
    """``reader.messages(**selection)``, with a record that cannot be read (a corrupt chunk,
    a half-written record) raised as :class:`BagError` naming the time it follows.

    Raises:
        BagError: the bag is corrupt after the messages yielded so far.
    """
    last = None
    try:
        for connection, timestamp, data in reader.messages(**selection):
            last = timestamp
            yield connection, timestamp, data
    except BagError:
        raise
    except Exception as error:  # zstd, struct, CRC, rosbags' own errors
        where = "at its start" if last is None else f"after t = {last / 1e9:.9f} s"
        detail = _first_line(error)
        raise BagError(f"bag '{reader.path}' is corrupt {where} ({type(error).__name__}"
                       f"{': ' + detail if detail else ''}); `nao bag reindex` recovers "
                       "the readable part") from None


@dataclass(frozen=True)
class TopicSummary:
    name: str
    type: str
    message_count: int
    serialization_format: str
    offered_qos_profiles: tuple[Qos, ...]
    type_hash: str


@dataclass(frozen=True)
class BagSummary:
    """What ``nao bag info`` prints. Times in ns; ``end_ns`` is the last message's time."""

    path: Path
    files: tuple[str, ...]
    size_bytes: int
    storage_id: str
    ros_distro: str
    start_ns: int
    end_ns: int
    message_count: int
    topics: tuple[TopicSummary, ...]

    @property
    def duration_ns(self) -> int:
        return max(0, self.end_ns - self.start_ns) if self.message_count else 0


def _topic_summary(connections: Sequence[Connection]) -> TopicSummary:
    first = connections[0]
    return TopicSummary(
        name=first.topic,
        type=first.msgtype,
        message_count=sum(c.msgcount for c in connections),
        serialization_format=getattr(first.ext, "serialization_format", "cdr"),
        offered_qos_profiles=tuple(getattr(first.ext, "offered_qos_profiles", ())),
        type_hash=first.digest,
    )


def summarize(path: str | Path) -> BagSummary:
    """Summary of a bag (counts, times, topics with their types and offered QoS)."""
    path = resolve_bag(path)
    with open_bag(path) as reader:
        files = [path] if path.is_file() else [path / Path(str(f["path"])).name
                                              for f in getattr(reader.storage, "files", [])]
        if not files and path.is_dir():
            files = sorted(path.glob("*.mcap"))
        by_topic: dict[str, list[Connection]] = {}
        for connection in reader.connections:
            by_topic.setdefault(connection.topic, []).append(connection)
        count = reader.message_count
        return BagSummary(
            path=path,
            files=tuple(f.name for f in files),
            size_bytes=sum(f.stat().st_size for f in files if f.exists()),
            storage_id="mcap",
            ros_distro=reader.ros_distro or "unknown",
            start_ns=reader.start_time if count else 0,
            # rosbags reports the end as exclusive (last message + 1 ns).
            end_ns=reader.end_time - 1 if count else 0,
            message_count=count,
            topics=tuple(_topic_summary(c) for c in by_topic.values()),
        )


def read_messages(path: str | Path, topics: Sequence[str] = ()
                  ) -> Iterator[tuple[str, str, int, bytes]]:
    """``(topic, type, timestamp_ns, data)`` of every message, in time order."""
    with open_bag(path) as reader:
        connections = [c for c in reader.connections if not topics or c.topic in topics]
        if not connections:
            return
        for connection, timestamp, data in iter_messages(reader, connections=connections):
            yield connection.topic, connection.msgtype, timestamp, bytes(data)
