"""Write a rosbag2 bag: one MCAP file (``ros2`` profile) plus ``metadata.yaml`` (version 9).

Built on ``mcap.writer.Writer`` instead of rosbags' writer because a recorder must bound what
a crash loses: rosbags closes a chunk only every 1 MiB and keeps the schemas and channels in
the pending chunk, so a slow topic could stay in memory for minutes. Here a chunk is closed,
written and flushed to the OS when it holds ``chunk_size`` bytes or when its first message is
``flush_interval`` seconds old (:meth:`BagWriter.maybe_flush`, called by the recorder's
timer). A SIGKILL then loses at most the chunk in progress; ``nao bag reindex`` rebuilds the
summary and ``metadata.yaml`` from the chunks on disk (:mod:`nao_bringup.bag.recovery`).

Layout written, as rosbag2's MCAP plugin does: one schema per type (``ros2msg`` text), one
channel per topic (``cdr``; metadata ``offered_qos_profiles`` as v9 YAML and
``topic_type_hash``), messages with ``log_time = publish_time`` = receive time [ns], zstd
chunks with CRCs, summary with statistics and indexes, and at close a ``rosbag2`` metadata
record holding ``serialized_metadata``.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from rosbags.interfaces import Qos

from nao_bringup.bag import recording_lock
from nao_bringup.bag.metadata import (
    FileStats,
    TopicMetadata,
    build_metadata,
    dump_yaml,
    write_metadata_file,
)
from nao_bringup.bag.qos import dump_offered_qos

DEFAULT_CHUNK_SIZE = 1024 * 1024  # bytes of uncompressed records per chunk
DEFAULT_FLUSH_INTERVAL = 1.0  # s, maximal age of the chunk in progress
_MESSAGE_OVERHEAD = 31  # bytes of an MCAP Message record besides its data
_LIBRARY = "nao_bringup bag writer (mcap python)"


class BagWriteError(RuntimeError):
    """The bag cannot be written (file exists, unknown topic, writer closed)."""


@dataclass(frozen=True)
class TopicSpec:
    """A topic to record: its metadata and the MCAP schema of its type."""

    name: str
    type: str  # pkg/msg/Type
    schema_text: str  # ros2msg definition with dependencies
    type_hash: str = ""  # RIHS01_<hex>
    offered_qos_profiles: tuple[Qos, ...] = ()
    schema_encoding: str = "ros2msg"
    serialization_format: str = "cdr"

    @property
    def metadata(self) -> TopicMetadata:
        return TopicMetadata(self.name, self.type, self.serialization_format,
                             tuple(self.offered_qos_profiles), self.type_hash)


def default_file_name(directory: Path) -> str:
    """rosbag2's name of the first storage file: ``<directory name>_0.mcap``."""
    return f"{directory.name}_0.mcap"


class BagWriter:
    """Writes one bag directory; use as a context manager or call :meth:`close`.

    Args:
        directory: bag directory, created if needed; its storage file must not exist yet.
        file_name: storage file name (default ``<directory name>_0.mcap``).
        chunk_size: close a chunk once it holds this many bytes (uncompressed).
        flush_interval: :meth:`maybe_flush` closes a chunk whose first message is older [s].
        compression: ``"zstd"``, ``"lz4"`` or ``""`` per chunk.
        ros_distro: written to ``metadata.yaml`` (default: ``$ROS_DISTRO`` or ``jazzy``).
        monotonic: clock for the chunk age [s].
    """

    def __init__(
        self,
        directory: str | Path,
        *,
        file_name: str | None = None,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        flush_interval: float = DEFAULT_FLUSH_INTERVAL,
        compression: str = "zstd",
        ros_distro: str | None = None,
        monotonic: Callable[[], float] = time.monotonic,
    ) -> None:
        compressions = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                        "": CompressionType.NONE, "none": CompressionType.NONE}
        if compression not in compressions:
            raise BagWriteError(f"unknown chunk compression '{compression}'")
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.path = self.directory / (file_name or default_file_name(self.directory))
        try:
            self._file = self.path.open("xb")
        except FileExistsError:
            raise BagWriteError(f"'{self.path}' exists already, not overwriting") from None
        # `bag reindex`, `info` and `play` see it is in use; a handle of its own, so that the
        # lock lasts until metadata.yaml is written, after the data file is closed
        self._lock = self.path.open("rb")
        recording_lock.hold(self._lock)
        # The writer itself never closes a chunk (chunk_size huge): this class decides when,
        # so that each closed chunk is also flushed to the OS at once.
        self._mcap = McapWriter(self._file, chunk_size=2**62, compression=compressions[compression])
        self._mcap.start(profile="ros2", library=_LIBRARY)
        self._mcap.flush()  # the header on disk at once: a killed recorder's file is an MCAP
        self.chunk_size = chunk_size
        self.flush_interval = flush_interval
        self.ros_distro = ros_distro or os.environ.get("ROS_DISTRO") or "jazzy"
        self._monotonic = monotonic
        self._schemas: dict[tuple[str, str], int] = {}
        self._topics: dict[str, tuple[TopicSpec, int]] = {}
        self._sequence: dict[str, int] = {}
        self.stats = FileStats(self.path.name)
        self._pending_bytes = 0
        self._pending_since: float | None = None
        self.chunks_written = 0
        self.closed = False

    # -- topics and messages -------------------------------------------------------------

    @property
    def topics(self) -> list[TopicSpec]:
        return [spec for spec, _ in self._topics.values()]

    def has_topic(self, name: str) -> bool:
        return name in self._topics

    def add_topic(self, spec: TopicSpec) -> None:
        """Register a topic (schema + channel). Each topic name can be added once."""
        self._check_open()
        if spec.name in self._topics:
            raise BagWriteError(f"topic '{spec.name}' is already in the bag")
        key = (spec.type, spec.schema_text)
        if key not in self._schemas:
            self._schemas[key] = self._mcap.register_schema(
                spec.type, spec.schema_encoding, spec.schema_text.encode())
        metadata = {"offered_qos_profiles": dump_offered_qos(spec.offered_qos_profiles),
                    "topic_type_hash": spec.type_hash}
        channel = self._mcap.register_channel(
            spec.name, spec.serialization_format, self._schemas[key], metadata)
        self._topics[spec.name] = (spec, channel)
        self._sequence[spec.name] = 0

    def write(self, topic: str, timestamp_ns: int, data: bytes,
              publish_time_ns: int | None = None) -> None:
        """Append one serialized message (CDR, 4-byte header included) received at a time [ns]."""
        self._check_open()
        try:
            _, channel = self._topics[topic]
        except KeyError:
            raise BagWriteError(f"topic '{topic}' was not added to the bag") from None
        self._sequence[topic] += 1
        self._mcap.add_message(channel, log_time=timestamp_ns, data=data,
                               publish_time=timestamp_ns if publish_time_ns is None
                               else publish_time_ns, sequence=self._sequence[topic])
        self.stats.add(topic, timestamp_ns)
        if self._pending_since is None:
            self._pending_since = self._monotonic()
        self._pending_bytes += len(data) + _MESSAGE_OVERHEAD
        if self._pending_bytes >= self.chunk_size:
            self.flush()

    # -- chunks ----------------------------------------------------------------------------

    @property
    def pending_bytes(self) -> int:
        """Bytes of messages in the chunk in progress (lost on a crash)."""
        return self._pending_bytes

    def maybe_flush(self) -> bool:
        """Close the chunk in progress if it is ``flush_interval`` old; True if it did."""
        if self._pending_since is not None and not self.closed and \
                self._monotonic() - self._pending_since >= self.flush_interval:
            self.flush()
            return True
        return False

    def flush(self) -> None:
        """Close the chunk in progress (if it has messages) and flush the file to the OS."""
        self._check_open()
        if self._pending_since is not None:
            self.chunks_written += 1
        self._mcap.flush()
        self._pending_bytes = 0
        self._pending_since = None

    # -- closing ---------------------------------------------------------------------------

    def metadata(self) -> dict[str, Any]:
        """The ``rosbag2_bagfile_information`` map of what was written so far."""
        return build_metadata([s.metadata for s in self.topics], [self.stats],
                              ros_distro=self.ros_distro)

    def close(self) -> dict[str, Any]:
        """Write the last chunk, the ``rosbag2`` record, the summary and ``metadata.yaml``."""
        if self.closed:
            return self.metadata()
        info = self.metadata()
        self.flush()
        self._mcap.add_metadata("rosbag2", {"serialized_metadata": dump_yaml(info).strip()})
        self._mcap.finish()
        self._file.close()
        self.closed = True
        try:
            write_metadata_file(self.directory, info)
        finally:
            self._lock.close()
        return info

    def abort(self) -> None:
        """Close the file without summary or ``metadata.yaml`` (what a crash leaves)."""
        if not self.closed:
            self.closed = True
            self._file.close()
            self._lock.close()

    def _check_open(self) -> None:
        if self.closed:
            raise BagWriteError(f"bag '{self.directory}' is closed")

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_bag(directory: str | Path, topics: Sequence[TopicSpec],
              messages: Sequence[tuple[str, int, bytes]], **options: Any) -> dict[str, Any]:
    """Write a complete bag from ``(topic, timestamp_ns, data)`` tuples (tests, tools)."""
    with BagWriter(directory, **options) as writer:
        for spec in topics:
            writer.add_topic(spec)
        for topic, timestamp, data in messages:
            writer.write(topic, timestamp, data)
    return writer.metadata()
