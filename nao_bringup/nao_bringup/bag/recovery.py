"""Recover bags whose recorder died without closing them (``nao bag reindex DIR``).

A recorder killed with SIGKILL leaves ``<name>_0.mcap`` without summary, footer or the
``rosbag2`` record, possibly ending in a half-written record, and no ``metadata.yaml``.
:func:`scan_mcap` reads the records sequentially with ``mcap``'s ``StreamReader`` (chunks
unpacked and CRC-checked one by one). A chunk whose record is whole but whose content is
corrupt (a failed CRC, a zstd error) is skipped and the scan goes on after it; it stops at the
first record that is truncated or whose framing is corrupt: every message of the good chunks
before it is kept, the rest is lost.

:func:`reindex` then, for each ``.mcap`` of the directory:

* complete file (it has a footer) in which every chunk was read: kept as is;
* otherwise: renamed to ``<file>.orig`` and rewritten as a complete MCAP from the recovered
  schemas, channels (topic, type, QoS, type hash) and messages with
  :class:`~nao_bringup.bag.writer.BagWriter`. The ``.orig`` is deleted only when nothing but
  the file's end was missing (no skipped chunk, no unread bytes: a recorder that died between
  two records); whenever data was dropped it is kept, as with ``keep_original``, and the
  report says so. An ``.orig`` left by an interrupted run is used as the source;

and writes ``metadata.yaml`` for all files, like ``ros2 bag reindex``.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.records import Channel, Chunk, Footer, Header, Message, Schema
from mcap.stream_reader import StreamReader, breakup_chunk

from nao_bringup.bag import recording_lock
from nao_bringup.bag.metadata import FileStats, TopicMetadata, build_metadata, write_metadata_file
from nao_bringup.bag.qos import QosError, load_offered_qos
from nao_bringup.bag.reader import BagError
from nao_bringup.bag.writer import BagWriter, TopicSpec

ORIGINAL_SUFFIX = ".orig"


@dataclass
class ScanResult:
    """What the sequential scan of one MCAP file found."""

    path: Path
    profile: str = ""
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    stats: FileStats = field(default_factory=lambda: FileStats(""))
    chunks: int = 0
    skipped_chunks: list[str] = field(default_factory=list)  # why each corrupt chunk was skipped
    complete: bool = False  # footer reached: the file is a valid, closed MCAP
    error: str = ""  # why the scan stopped early ('' if it read the whole file)
    unread_bytes: int = 0  # bytes after the last record that could be read

    @property
    def lost_data(self) -> bool:
        """Whether records of the file could not be recovered (beyond a missing summary)."""
        return bool(self.skipped_chunks) or self.unread_bytes > 0


def _records(path: Path, result: ScanResult) -> Iterator[Schema | Channel | Message]:
    """Schemas, channels and messages of ``path`` in file order, up to the first bad record."""
    size = path.stat().st_size
    with path.open("rb") as stream:
        reader = StreamReader(stream, emit_chunks=True, validate_crcs=True,
                              record_size_limit=size)
        good_end = 0  # file offset after the last record that was read completely
        try:
            for record in reader.records:
                if isinstance(record, Header):
                    result.profile = record.profile
                elif isinstance(record, Chunk):
                    # Unpack (and CRC-check) before yielding anything of it: a chunk counts whole.
                    try:
                        inner = breakup_chunk(record, validate_crc=True)
                    except Exception as error:  # CRC, zstd, lz4, struct errors of its content
                        result.skipped_chunks.append(
                            f"chunk before byte {stream.tell()} ({_describe(error)})")
                        good_end = stream.tell()
                        continue
                    result.chunks += 1
                    yield from (r for r in inner if isinstance(r, (Schema, Channel, Message)))
                elif isinstance(record, (Schema, Channel, Message)):
                    yield record
                elif isinstance(record, Footer):
                    result.complete = True
                good_end = stream.tell()
        except Exception as error:  # truncation shows up as EndOfFile, struct, zstd, CRC errors
            if good_end == size:
                result.error = "no summary/footer: the file ends after its last complete record"
            else:
                result.unread_bytes = size - good_end
                result.error = (f"{size - good_end} trailing bytes after byte {good_end} are "
                                f"an incomplete record ({_describe(error)})")


def _describe(error: Exception) -> str:
    detail = str(error) or type(error).__name__
    return f"{type(error).__name__}: {detail}"


def scan_mcap(path: Path, on_message: Callable[[Channel, Message], None] | None = None
              ) -> ScanResult:
    """Read ``path`` sequentially, collecting schemas, channels and message statistics.

    ``on_message(channel, message)`` is called for each message that is kept.
    """
    result = ScanResult(path, stats=FileStats(path.name))
    for record in _records(path, result):
        if isinstance(record, Schema):
            result.schemas[record.id] = record
        elif isinstance(record, Channel):
            result.channels[record.id] = record
        else:
            channel = result.channels.get(record.channel_id)
            if channel is None:
                continue  # a message without its channel cannot be stored
            result.stats.add(channel.topic, record.log_time)
            if on_message is not None:
                on_message(channel, record)
    return result


def topic_spec(channel: Channel, schemas: dict[int, Schema]) -> TopicSpec:
    """Rebuild the topic of an MCAP channel written by a rosbag2-style writer."""
    schema = schemas.get(channel.schema_id)
    try:
        offers = tuple(load_offered_qos(channel.metadata.get("offered_qos_profiles", "")))
    except QosError:
        offers = ()
    return TopicSpec(
        name=channel.topic,
        type=schema.name if schema else "",
        schema_text=schema.data.decode(errors="replace") if schema else "",
        type_hash=channel.metadata.get("topic_type_hash", ""),
        offered_qos_profiles=offers,
        schema_encoding=schema.encoding if schema else "",
        serialization_format=channel.message_encoding,
    )


@dataclass
class FileReport:
    path: str
    complete: bool  # was already a valid MCAP
    rewritten: bool
    message_count: int
    chunks: int
    error: str  # where the scan of an incomplete file stopped
    skipped_chunks: tuple[str, ...] = ()  # corrupt chunks left out of the rewrite
    original_kept: str = ""  # the .orig left beside the file (data was dropped, or asked for)


@dataclass
class ReindexReport:
    directory: Path
    files: list[FileReport]
    metadata: dict[str, Any]

    @property
    def message_count(self) -> int:
        return int(self.metadata["message_count"])


def _storage_index(path: Path) -> tuple[int, str]:
    match = re.search(r"_(\d+)\.mcap$", path.name)
    return (int(match.group(1)) if match else 0, path.name)


def _sources(directory: Path) -> list[tuple[Path, Path]]:
    """``(source to read, final file name)`` per storage file of the directory."""
    finals = {p for p in directory.glob("*.mcap")}
    finals |= {p.with_name(p.name[: -len(ORIGINAL_SUFFIX)])
               for p in directory.glob(f"*.mcap{ORIGINAL_SUFFIX}")}
    pairs = []
    for final in sorted(finals, key=_storage_index):
        original = final.with_name(final.name + ORIGINAL_SUFFIX)
        pairs.append((original if original.exists() else final, final))
    return pairs


def _rewrite(source: Path, final: Path, scan: ScanResult) -> None:
    """Write the recoverable content of ``source`` (scanned as ``scan``) as a complete MCAP."""
    if final.exists():
        final.unlink()  # a partial rewrite left by an interrupted run
    writer = BagWriter(final.parent, file_name=final.name)
    channels = {}  # source channel id -> topic name in the new file
    try:
        for channel in sorted(scan.channels.values(), key=lambda c: c.id):
            if not writer.has_topic(channel.topic):
                writer.add_topic(topic_spec(channel, scan.schemas))
            channels[channel.id] = channel.topic

        def copy(channel: Channel, message: Message) -> None:
            if channel.id in channels:
                writer.write(channels[channel.id], message.log_time, message.data,
                             message.publish_time)

        scan_mcap(source, copy)
        writer.close()  # also writes metadata.yaml; reindex rewrites it for all files
    except BaseException:
        writer.abort()
        raise


def reindex(directory: str | Path, *, keep_original: bool = False) -> ReindexReport:
    """Make ``directory`` a complete bag again; see the module docstring.

    Raises:
        BagError: no such directory, no ``.mcap`` file, a file that is not a ros2 MCAP, or
            one that a recorder still writes.
    """
    directory = Path(directory)
    if directory.is_file():
        raise BagError(f"'{directory}' is a file: reindex takes the bag directory "
                       f"('{directory.parent}')")
    if not directory.is_dir():
        raise BagError(f"bag directory '{directory}' does not exist")
    sources = _sources(directory)
    if not sources:
        raise BagError(f"'{directory}' has no .mcap file to reindex")
    live = [source.name for source, _ in sources if recording_lock.being_recorded(source)]
    if live:
        raise BagError(f"'{live[0]}' is still being recorded (a recorder has it open): stop "
                       "the recorder, which closes the bag; reindex is for a recorder that died")
    reports: list[FileReport] = []
    stats: list[FileStats] = []
    topics: dict[str, TopicMetadata] = {}
    for source, final in sources:
        scan = scan_mcap(source)
        if scan.profile != "ros2":
            reason = scan.error or f"profile '{scan.profile}'"
            raise BagError(f"'{source.name}' is not a ros2 MCAP file ({reason})")
        rewritten = not (scan.complete and not scan.skipped_chunks and source == final)
        kept = ""
        if rewritten:
            if source == final:
                source = final.rename(final.with_name(final.name + ORIGINAL_SUFFIX))
            _rewrite(source, final, scan)
            if keep_original or scan.lost_data:
                kept = source.name
            else:
                source.unlink()
        for channel in sorted(scan.channels.values(), key=lambda c: c.id):
            topics.setdefault(channel.topic, topic_spec(channel, scan.schemas).metadata)
        scan.stats.path = final.name
        stats.append(scan.stats)
        reports.append(FileReport(final.name, not rewritten, rewritten,
                                  scan.stats.message_count, scan.chunks, scan.error,
                                  tuple(scan.skipped_chunks), kept))
    distro = os.environ.get("ROS_DISTRO") or "jazzy"
    info = build_metadata(list(topics.values()), stats, ros_distro=distro)
    write_metadata_file(directory, info)
    return ReindexReport(directory, reports, info)
