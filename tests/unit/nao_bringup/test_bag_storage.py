"""The rclpy-free bag core: message definitions and hashes, QoS conversion, writing bags that
independent readers (rosbags, the mcap library, mcap-ros2 decoding) accept, info, playback
timing, topic selection, and recovery of bags whose recorder died."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.interfaces import QosDurability, QosHistory, QosLiveliness, QosReliability
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from nao_bringup.bag.info import format_info
from nao_bringup.bag.metadata import METADATA_FILE
from nao_bringup.bag.playback import ClockTicker, PlaybackTimeline, start_time_ns
from nao_bringup.bag.qos import (
    INFINITE_NS,
    QosError,
    dump_offered_qos,
    load_offered_qos,
    load_qos_overrides,
    make_qos,
    playback_qos,
    qos_from_dict,
    qos_from_profile,
    qos_to_dict,
    recording_qos,
)
from nao_bringup.bag.reader import BagError, read_messages, summarize
from nao_bringup.bag.recorder_node import to_rclpy_qos
from nao_bringup.bag.recovery import reindex, scan_mcap
from nao_bringup.bag.selection import TopicSelection
from nao_bringup.bag.typedefs import (
    TypeDefinitionError,
    TypeDefinitions,
    installed_message_types,
    share_dirs,
)
from nao_bringup.bag.writer import BagWriteError, BagWriter, TopicSpec, write_bag
from nao_bringup.interfaces import get_message_class

TYPES = TypeDefinitions()
LATCHED = make_qos(depth=1, durability=QosDurability.TRANSIENT_LOCAL)
BEST_EFFORT = make_qos(depth=5, reliability=QosReliability.BEST_EFFORT)


def rosidl_hash(type_name: str) -> str:
    package, _, name = type_name.split("/")
    for directory in share_dirs():
        path = directory / package / "msg" / f"{name}.json"
        if path.is_file():
            hashes = json.loads(path.read_text())["type_hashes"]
            return next(h["hash_string"] for h in hashes if h["type_name"] == type_name)
    raise LookupError(type_name)


def spec(topic: str, type_name: str, *offers) -> TopicSpec:
    definition = TYPES.get(type_name)
    return TopicSpec(topic, definition.name, definition.text, definition.type_hash, offers)


def make_messages() -> list[tuple[str, int, bytes]]:
    """(topic, t [ns], cdr) of three types, interleaved, with the payloads varying in size.

    Made once: rclpy's serializer leaves alignment padding uninitialized, so serializing the
    same message twice can give different bytes.
    """
    from sensor_msgs.msg import PointCloud2

    from nao_msgs.msg import FootPressure
    from tf2_msgs.msg import TFMessage

    messages = [("/tf_static", 1_000, serialize_message(TFMessage()))]
    for i in range(300):
        fp = FootPressure(left_total=float(i), left_contact=bool(i % 2))
        messages.append(("/foot_pressure", 2_000 + i * 1_000_000, serialize_message(fp)))
        if i % 3 == 0:
            cloud = PointCloud2(width=i, point_step=1, row_step=i, data=bytes(range(i % 256)) * 4)
            messages.append(("/points", 2_500 + i * 1_000_000, serialize_message(cloud)))
    return messages


MESSAGES = make_messages()


def sample_messages() -> list[tuple[str, int, bytes]]:
    return list(MESSAGES)


SPECS = [spec("/tf_static", "tf2_msgs/msg/TFMessage", LATCHED),
         spec("/foot_pressure", "nao_msgs/FootPressure", make_qos()),
         spec("/points", "sensor_msgs/msg/PointCloud2", BEST_EFFORT, make_qos())]


@pytest.fixture
def bag(tmp_path) -> Path:
    write_bag(tmp_path / "bag", SPECS, sample_messages(), chunk_size=4096)
    return tmp_path / "bag"


# -- message definitions -------------------------------------------------------------------

@pytest.mark.parametrize("type_name", ["nao_msgs/msg/FootPressure", "nao_msgs/msg/FootstepPlan",
                                       "tf2_msgs/msg/TFMessage", "sensor_msgs/msg/PointCloud2",
                                       "sensor_msgs/msg/JointState"])
def test_definition_text_and_hash(type_name):
    definition = TYPES.get(type_name)
    assert definition.encoding == "ros2msg"
    top, *deps = definition.text.split("=" * 80 + "\n")
    assert top.strip() and deps, definition.text
    assert all(d.startswith("MSG: ") for d in deps)
    assert "MSG: std_msgs/Header\n" in definition.text or type_name.endswith("TFMessage")
    # what rosidl generated for the installed type, and what rosbags computes from the .msg
    assert definition.type_hash == rosidl_hash(type_name)
    assert TYPES.computed_hash(type_name) == rosidl_hash(type_name)
    # the text alone is enough to decode a message (what Foxglove does, via mcap-ros2)
    decode = DecoderFactory().decoder_for(
        "cdr", Schema(id=1, name=type_name, encoding="ros2msg", data=definition.text.encode()))
    cls = get_message_class(type_name)
    message = cls()
    if hasattr(message, "header"):
        message.header.frame_id = "base_link"
    decoded = decode(serialize_message(message))
    if hasattr(message, "header"):
        assert decoded.header.frame_id == "base_link"
    # ... and rosbags, given the definitions split at the separator lines
    store = get_typestore(Stores.EMPTY)
    for part in deps:
        name, body = part.split("\n", 1)
        store.register(get_types_from_msg(body, name[len("MSG: "):]))
    store.register(get_types_from_msg(top, type_name))
    assert store.hash_rihs01(type_name) == rosidl_hash(type_name) or "char" in definition.text


def test_every_installed_message_type_resolves():
    names = installed_message_types()
    assert len(names) > 100
    failures = {}
    for name in names:
        try:
            definition = TYPES.get(name)
        except TypeDefinitionError as error:
            failures[name] = str(error)
            continue
        assert definition.type_hash == rosidl_hash(name), name
    # rosbags' .msg parser has no wstring: only test_msgs' wide-string types may fail
    assert set(failures) <= {"test_msgs/msg/WStrings"}, failures


def test_computed_hash_matches_rosidl_for_robot_packages():
    packages = ("nao_msgs", "tf2_msgs", "sensor_msgs", "geometry_msgs", "std_msgs", "nav_msgs",
                "builtin_interfaces")
    names = [n for n in installed_message_types() if n.split("/")[0] in packages]
    mismatched = {n for n in names if TYPES.computed_hash(n) != rosidl_hash(n)}
    # rosbags hashes 'char' fields unlike rosidl (the rosidl .json hash is what bags store)
    uses_char = {n for n in names
                 if any(line.split()[:1] in (["char"], ["char[]"]) or line.startswith("char[")
                        for line in TYPES.get(n).text.splitlines())}
    assert "std_msgs/msg/Char" in uses_char
    assert mismatched <= uses_char, mismatched - uses_char
    assert not any(n.startswith(("nao_msgs/", "tf2_msgs/")) for n in mismatched)


def test_unknown_types_are_reported():
    with pytest.raises(TypeDefinitionError, match="no definition"):
        TYPES.get("nao_msgs/msg/DoesNotExist")
    with pytest.raises(TypeDefinitionError):
        TYPES.get("not a type")
    with pytest.raises(TypeDefinitionError, match="not a message"):
        TYPES.get("std_srvs/srv/Trigger")


# -- QoS -----------------------------------------------------------------------------------

def test_qos_v9_map_round_trip_and_infinite_durations():
    qos = make_qos(depth=7, durability=QosDurability.TRANSIENT_LOCAL, deadline_ns=INFINITE_NS,
                   lifespan_ns=10 * 10**9, liveliness=QosLiveliness.AUTOMATIC)
    item = qos_to_dict(qos)
    assert item["durability"] == "transient_local" and item["history"] == "keep_last"
    assert item["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    assert list(item) == ["history", "depth", "reliability", "durability", "deadline",
                          "lifespan", "liveliness", "liveliness_lease_duration",
                          "avoid_ros_namespace_conventions"]
    assert qos_from_dict(item) == qos
    assert load_offered_qos(dump_offered_qos([qos, BEST_EFFORT])) == [qos, BEST_EFFORT]
    assert load_offered_qos("") == []


def test_qos_v8_integer_form_is_read():
    v8 = ("- history: 1\n  depth: 1\n  reliability: 1\n  durability: 1\n"
          "  deadline: {sec: 0, nsec: 0}\n  lifespan: {sec: 0, nsec: 0}\n  liveliness: 1\n"
          "  liveliness_lease_duration: {sec: 0, nsec: 0}\n"
          "  avoid_ros_namespace_conventions: false\n")
    (qos,) = load_offered_qos(v8)
    assert qos.durability == QosDurability.TRANSIENT_LOCAL and qos.depth == 1


def test_qos_rclpy_conversions():
    profile = QoSProfile(depth=3, reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    qos = qos_from_profile(profile)
    assert (qos.depth, qos.reliability, qos.durability) == (
        3, QosReliability.BEST_EFFORT, QosDurability.TRANSIENT_LOCAL)
    back = to_rclpy_qos(qos)
    assert back == profile
    assert to_rclpy_qos(make_qos(deadline_ns=INFINITE_NS)).deadline.nanoseconds == INFINITE_NS


def test_recording_qos_matches_all_offers():
    reliable_latched = make_qos(durability=QosDurability.TRANSIENT_LOCAL)
    qos = recording_qos([reliable_latched, reliable_latched])
    assert (qos.reliability, qos.durability) == (QosReliability.RELIABLE,
                                                 QosDurability.TRANSIENT_LOCAL)
    mixed = recording_qos([reliable_latched, BEST_EFFORT])
    assert (mixed.reliability, mixed.durability) == (QosReliability.BEST_EFFORT,
                                                     QosDurability.VOLATILE)
    assert recording_qos([]).history == QosHistory.KEEP_LAST and recording_qos([]).depth >= 100


def test_playback_qos_follows_recorded_offers():
    # DDS discovery reports history unknown / depth 0 and infinite durations
    offered = make_qos(history=QosHistory.UNKNOWN, depth=0,
                       durability=QosDurability.TRANSIENT_LOCAL, deadline_ns=INFINITE_NS,
                       liveliness=QosLiveliness.AUTOMATIC)
    qos = playback_qos([offered])
    assert qos.history == QosHistory.KEEP_LAST and qos.depth >= 1
    assert qos.durability == QosDurability.TRANSIENT_LOCAL
    assert qos.reliability == QosReliability.RELIABLE
    assert qos.liveliness == QosLiveliness.AUTOMATIC
    be = playback_qos([BEST_EFFORT])
    assert be.reliability == QosReliability.BEST_EFFORT and be.depth >= 5
    disagreeing = playback_qos([offered, BEST_EFFORT])
    assert (disagreeing.reliability, disagreeing.durability) == (QosReliability.RELIABLE,
                                                                 QosDurability.VOLATILE)
    assert playback_qos([]).reliability == QosReliability.RELIABLE


def test_qos_overrides_file(tmp_path):
    path = tmp_path / "overrides.yaml"
    path.write_text("/tf_static:\n  durability: transient_local\n  depth: 3\n"
                    "/scan: {reliability: best_effort, deadline: {sec: 1, nsec: 5}}\n")
    overrides = load_qos_overrides(path)
    assert overrides["/tf_static"].durability == QosDurability.TRANSIENT_LOCAL
    assert overrides["/tf_static"].depth == 3
    assert overrides["/tf_static"].reliability == QosReliability.RELIABLE  # rosbag2 default
    assert overrides["/scan"].deadline.nsec == 5
    path.write_text("/x: {durability: sometimes}\n")
    with pytest.raises(QosError, match="durability"):
        load_qos_overrides(path)
    path.write_text("/x: {colour: red}\n")
    with pytest.raises(QosError, match="unknown QoS keys"):
        load_qos_overrides(path)
    with pytest.raises(QosError, match="cannot read"):
        load_qos_overrides(tmp_path / "missing.yaml")
    path.write_text("scan: {depth: 3}\n")  # relative: the nodes' root namespace
    assert load_qos_overrides(path)["/scan"].depth == 3
    path.write_text("scan: {depth: 3}\n/scan: {depth: 4}\n")
    with pytest.raises(QosError, match="given twice"):
        load_qos_overrides(path)
    path.write_text("/scan: {depth: 3\n/x: [\n")
    with pytest.raises(QosError, match=r"overrides.yaml:\d+:\d+' is not valid YAML") as error:
        load_qos_overrides(path)
    assert "\n" not in str(error.value)


# -- writing and reading ---------------------------------------------------------------------

def test_metadata_yaml_layout(bag):
    text = (bag / METADATA_FILE).read_text()
    info = yaml.safe_load(text)["rosbag2_bagfile_information"]
    assert list(info) == ["version", "storage_identifier", "duration", "starting_time",
                          "message_count", "topics_with_message_count", "compression_format",
                          "compression_mode", "relative_file_paths", "files", "custom_data",
                          "ros_distro"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["bag_0.mcap"]
    assert "custom_data: ~" in text
    messages = sample_messages()
    assert info["message_count"] == len(messages)
    assert info["starting_time"]["nanoseconds_since_epoch"] == min(t for _, t, _ in messages)
    assert info["duration"]["nanoseconds"] == max(t for _, t, _ in messages) - 1_000
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert topics["/foot_pressure"]["message_count"] == 300
    meta = topics["/tf_static"]["topic_metadata"]
    assert meta["type"] == "tf2_msgs/msg/TFMessage"
    assert meta["offered_qos_profiles"][0]["durability"] == "transient_local"
    assert meta["type_description_hash"] == rosidl_hash("tf2_msgs/msg/TFMessage")


def test_rosbags_reads_counts_qos_and_payloads(bag):
    messages = sample_messages()
    with Reader(bag) as reader:
        topics = {c.topic: c for c in reader.connections}
        assert topics["/points"].msgcount == 100 and topics["/tf_static"].msgcount == 1
        assert topics["/points"].ext.offered_qos_profiles == [BEST_EFFORT, make_qos()]
        assert topics["/tf_static"].ext.offered_qos_profiles[0].durability == \
            QosDurability.TRANSIENT_LOCAL
        assert topics["/foot_pressure"].msgtype == "nao_msgs/msg/FootPressure"
        assert topics["/foot_pressure"].msgdef.data == TYPES.get("nao_msgs/FootPressure").text
        got = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
    assert got == sorted(messages, key=lambda m: m[1])
    from nao_msgs.msg import FootPressure
    pressures = [data for topic, _, data in got if topic == "/foot_pressure"]
    assert deserialize_message(pressures[2], FootPressure).left_total == 2.0


def test_mcap_library_reads_summary_and_decodes(bag):
    with (bag / "bag_0.mcap").open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert summary.statistics.message_count == len(sample_messages())
        assert summary.statistics.chunk_count > 3  # chunk_size=4096
        channels = {c.topic: c for c in summary.channels.values()}
        assert channels["/points"].message_encoding == "cdr"
        assert channels["/points"].metadata["topic_type_hash"] == \
            rosidl_hash("sensor_msgs/msg/PointCloud2")
        assert "transient_local" in channels["/tf_static"].metadata["offered_qos_profiles"]
        assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
        records = {m.name: m for m in reader.iter_metadata()}
        stored = yaml.safe_load(records["rosbag2"].metadata["serialized_metadata"])
        assert stored["message_count"] == len(sample_messages())
        decoded = [d for _, c, _, d in reader.iter_decoded_messages(topics=["/foot_pressure"])]
    assert [d.left_total for d in decoded] == [float(i) for i in range(300)]


def test_time_and_size_based_chunks(tmp_path):
    now = [0.0]
    writer = BagWriter(tmp_path / "b", chunk_size=10_000, flush_interval=1.0,
                       monotonic=lambda: now[0])
    writer.add_topic(spec("/s", "std_msgs/msg/String"))
    writer.write("/s", 1, b"\0\1\0\0" + bytes(96))
    now[0] = 0.5
    assert not writer.maybe_flush() and writer.pending_bytes > 0
    now[0] = 1.0
    assert writer.maybe_flush() and writer.pending_bytes == 0 and writer.chunks_written == 1
    size_after_flush = writer.path.stat().st_size  # the chunk is in the file, not in a buffer
    assert size_after_flush > 100
    for i in range(10):
        writer.write("/s", 2 + i, b"\0\1\0\0" + bytes(2_000))
    assert writer.chunks_written == 3  # every ~5 messages (10 kB)
    with pytest.raises(BagWriteError, match="not added"):
        writer.write("/other", 1, b"")
    with pytest.raises(BagWriteError, match="already"):
        writer.add_topic(spec("/s", "std_msgs/msg/String"))
    writer.close()
    assert summarize(tmp_path / "b").message_count == 11
    with pytest.raises(BagWriteError, match="exists already"):
        BagWriter(tmp_path / "b")


def test_empty_bag(tmp_path):
    write_bag(tmp_path / "e", [spec("/s", "std_msgs/msg/String")], [])
    summary = summarize(tmp_path / "e")
    assert summary.message_count == 0 and summary.topics[0].message_count == 0
    assert "Messages:          0" in format_info(summary)


def test_info_summary_and_table(bag):
    summary = summarize(bag)
    assert summary.files == ("bag_0.mcap",)
    assert summary.message_count == len(sample_messages())
    assert summary.start_ns == 1_000 and summary.end_ns == 2_000 + 299 * 1_000_000
    text = format_info(summary)
    assert "Storage id:        mcap" in text
    assert ("Topic: /tf_static | Type: tf2_msgs/msg/TFMessage | Count: 1 | "
            "Serialization Format: cdr | QoS: reliable/transient_local/keep_last(1)") in text
    assert "QoS: best_effort/volatile/keep_last(5); reliable/volatile/keep_last(10)" in text
    assert summarize(bag / "bag_0.mcap").message_count == summary.message_count  # bare file


def test_reader_errors(tmp_path, bag):
    with pytest.raises(BagError, match="does not exist"):
        summarize(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(BagError, match="not a bag"):
        summarize(tmp_path / "empty")
    (bag / METADATA_FILE).rename(tmp_path / "metadata.yaml")
    with pytest.raises(BagError, match="nao bag reindex"):
        summarize(bag)
    (bag / METADATA_FILE).write_text("rosbag2_bagfile_information: [")
    with pytest.raises(BagError, match="cannot read bag"):
        summarize(bag)
    shutil.copy(tmp_path / "metadata.yaml", bag / METADATA_FILE)
    with (bag / "bag_0.mcap").open("r+b") as f:
        f.truncate(os.path.getsize(bag / "bag_0.mcap") - 10)
    with pytest.raises(BagError, match="cannot read bag.*`nao bag reindex "):
        list(read_messages(bag))


# -- recovery --------------------------------------------------------------------------------

def killed_bag(directory: Path, close: bool = False
               ) -> tuple[list[tuple[str, int, bytes]], list[tuple[int, int]]]:
    """Write like a recorder that is then killed: chunks on disk, no summary, no metadata
    (``close``: closed properly instead).

    Returns the messages and, per closed chunk, (file size after it, messages written).
    """
    messages = sample_messages()
    writer = BagWriter(directory, chunk_size=4096)
    for s in SPECS:
        writer.add_topic(s)
    flushes = []
    for n, (topic, t, data) in enumerate(messages, 1):
        chunks = writer.chunks_written
        writer.write(topic, t, data)
        if writer.chunks_written != chunks:
            flushes.append((writer.path.stat().st_size, n))
    if close:
        writer.close()
    else:
        writer.abort()  # the messages of the chunk in progress are lost, like on SIGKILL
    return messages, flushes


def test_reindex_recovers_every_complete_chunk(tmp_path):
    messages, flushes = killed_bag(tmp_path / "k")
    assert len(flushes) > 5 and flushes[-1][1] < len(messages)
    mcap = tmp_path / "k" / "k_0.mcap"
    assert not (tmp_path / "k" / METADATA_FILE).exists()
    with pytest.raises(BagError, match="reindex"):
        summarize(tmp_path / "k")
    report = reindex(tmp_path / "k")
    assert report.files[0].rewritten and not report.files[0].complete
    assert report.message_count == flushes[-1][1]  # all messages up to the last chunk
    with Reader(tmp_path / "k") as reader:
        got = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
    assert got == sorted(messages[: flushes[-1][1]], key=lambda m: m[1])
    assert not mcap.with_name(mcap.name + ".orig").exists()
    # QoS and hashes survive the rewrite
    summary = summarize(tmp_path / "k")
    topics = {t.name: t for t in summary.topics}
    assert topics["/tf_static"].offered_qos_profiles == (LATCHED,)
    assert topics["/points"].type_hash == rosidl_hash("sensor_msgs/msg/PointCloud2")
    # a second run finds a complete file and leaves it alone
    again = reindex(tmp_path / "k")
    assert again.files[0].complete and again.message_count == report.message_count


def test_a_bag_being_recorded_is_not_reindexed(tmp_path):
    """reindex on a live recording renamed and deleted the file under the recorder: what it
    wrote afterwards was lost (a user's trial). The recorder's lock now refuses it, and info
    says the bag is being recorded, not that its recorder died."""
    writer = BagWriter(tmp_path / "live", chunk_size=256)
    for spec in SPECS:
        writer.add_topic(spec)
    messages = sample_messages()
    for topic, t, data in messages[:50]:
        writer.write(topic, t, data)
    with pytest.raises(BagError, match="still being recorded .* stop the recorder"):
        reindex(tmp_path / "live")
    with pytest.raises(BagError, match="is still being recorded"):
        summarize(tmp_path / "live")
    for topic, t, data in messages[50:100]:
        writer.write(topic, t, data)
    writer.close()
    assert summarize(tmp_path / "live").message_count == 100  # nothing lost
    assert reindex(tmp_path / "live").files[0].complete
    with pytest.raises(BagError, match="is a file: reindex takes the bag directory"):
        reindex(writer.path)
    writer.path.unlink()  # metadata.yaml alone: nothing reindex could rebuild
    with pytest.raises(BagError, match="the directory has no .mcap file") as error:
        summarize(tmp_path / "live")
    assert "reindex" not in str(error.value)


@pytest.mark.parametrize("cut", [1, 17, 500, 3000, 9001])
def test_reindex_after_truncation_keeps_a_prefix(tmp_path, cut):
    messages, flushes = killed_bag(tmp_path / "k")
    mcap = tmp_path / "k" / "k_0.mcap"
    size = max(flushes[-1][0] - cut, 0)
    with mcap.open("r+b") as f:
        f.truncate(size)
    lower = max((n for end, n in flushes if end <= size), default=0)
    upper = min((n for end, n in flushes if end > size), default=len(messages))
    report = reindex(tmp_path / "k", keep_original=True)
    assert lower <= report.message_count <= upper
    assert report.message_count > 0
    got = [(topic, t, data) for topic, _, t, data in read_messages(tmp_path / "k")]
    assert got == sorted(messages[: report.message_count], key=lambda m: m[1])
    assert mcap.with_name(mcap.name + ".orig").stat().st_size == size


@pytest.mark.parametrize("close", [False, True])
def test_reindex_skips_a_corrupt_chunk_and_keeps_the_original(tmp_path, close):
    messages, flushes = killed_bag(tmp_path / "k", close=close)
    mcap = tmp_path / "k" / "k_0.mcap"
    (begin, before), (end, after) = flushes[2], flushes[3]  # the 4th chunk: bytes, messages
    data = bytearray(mcap.read_bytes())
    data[(begin + end) // 2] ^= 0xFF  # inside its compressed records
    mcap.write_bytes(bytes(data))
    with pytest.raises(BagError, match="reindex"):
        list(read_messages(tmp_path / "k"))
    report = reindex(tmp_path / "k")
    file = report.files[0]
    assert file.rewritten and len(file.skipped_chunks) == 1
    assert file.original_kept == "k_0.mcap.orig"
    assert mcap.with_name("k_0.mcap.orig").read_bytes() == bytes(data)
    kept = messages[:before] + messages[after:(None if close else flushes[-1][1])]
    got = [(topic, t, data) for topic, _, t, data in read_messages(tmp_path / "k")]
    assert got == sorted(kept, key=lambda m: m[1])
    assert report.message_count == len(kept)


def test_reindex_of_closed_bag_without_metadata(tmp_path, bag):
    before = (bag / "bag_0.mcap").read_bytes()
    expected = yaml.safe_load((bag / METADATA_FILE).read_text())
    (bag / METADATA_FILE).unlink()
    report = reindex(bag)
    assert report.files[0].complete and not report.files[0].rewritten
    assert (bag / "bag_0.mcap").read_bytes() == before
    assert yaml.safe_load((bag / METADATA_FILE).read_text()) == expected


def test_reindex_errors(tmp_path):
    with pytest.raises(BagError, match="does not exist"):
        reindex(tmp_path / "none")
    (tmp_path / "d").mkdir()
    with pytest.raises(BagError, match="no .mcap"):
        reindex(tmp_path / "d")
    (tmp_path / "d" / "d_0.mcap").write_bytes(b"this is not an mcap file at all")
    with pytest.raises(BagError, match="not a ros2 MCAP"):
        reindex(tmp_path / "d")
    assert scan_mcap(tmp_path / "d" / "d_0.mcap").error


# -- playback timing and topic selection -----------------------------------------------------

def test_playback_timeline():
    timeline = PlaybackTimeline(bag_start_ns=10 * 10**9, wall_start=100.0, rate=2.0)
    assert timeline.wall_time(12 * 10**9) == pytest.approx(101.0)
    assert timeline.bag_time(101.0) == 12 * 10**9
    assert start_time_ns(5, 1.5) == 5 + 1_500_000_000
    with pytest.raises(ValueError):
        PlaybackTimeline(0, 0.0, rate=0.0)
    with pytest.raises(ValueError):
        start_time_ns(0, -1.0)


def test_clock_ticker():
    ticker = ClockTicker(hz=40.0, next_tick=0.0)
    ticks = []
    for step in range(1010):  # 1.01 s in 1 ms steps: ticks at 0, 0.025, ..., 1.0
        now = step / 1000
        if ticker.due(now):
            ticks.append(now)
            ticker.advance(now)
    assert len(ticks) == 41
    late = ClockTicker(hz=10.0, next_tick=0.0)
    late.advance(5.0)  # a stall: no burst of missed ticks afterwards
    assert late.next_tick == pytest.approx(5.1)
    assert not ClockTicker(hz=0.0, next_tick=0.0).due(1.0)


def test_topic_selection():
    everything = TopicSelection.create(all_topics=True)
    assert everything.selects("/tf") and everything.selects("/nao/joint_states")
    assert not everything.selects("/rosout") and not everything.selects("/parameter_events")
    assert not everything.selects("/walk/_action/status")
    assert TopicSelection.create(all_topics=True, include_hidden=True).selects("/a/_b")
    named = TopicSelection.create(["rosout", "/tf"])
    assert named.selects("/rosout") and named.selects("/tf") and not named.selects("/tf_static")
    regex = TopicSelection.create(regex="/nao/.*", exclude_regex=".*/image")
    assert regex.selects("/nao/imu") and not regex.selects("/nao/image")
    assert not regex.selects("/tf")
    searched = TopicSelection.create(regex="tf", exclude_regex="image")  # rosbag2: regex_search
    assert searched.selects("/tf") and searched.selects("/tf_static")
    assert not searched.selects("/joint_states")
    assert not TopicSelection.create(regex="tf", exclude_regex="static").selects("/tf_static")
    assert not TopicSelection.create(regex="^tf$").selects("/tf")
    assert TopicSelection.create().is_empty


@pytest.mark.parametrize(("entry", "reason"), [
    ("{deadline: .nan}", "invalid deadline"),
    ("{lifespan: -1}", "invalid lifespan"),
    ("{reliability: unknown}", "reliability 'unknown' can not be requested"),
    ("{history: unknown}", "history 'unknown' can not be requested"),
])
def test_qos_overrides_refuse_values_no_endpoint_can_use(tmp_path, entry, reason):
    path = tmp_path / "overrides.yaml"
    path.write_text(f"/x: {entry}\n")
    with pytest.raises(QosError, match=reason):
        load_qos_overrides(path)


def test_qos_overrides_take_an_infinite_deadline(tmp_path):
    path = tmp_path / "overrides.yaml"
    path.write_text("/x: {deadline: .inf}\n")
    from nao_bringup.bag.qos import INFINITE_NS, qos_time_ns

    assert qos_time_ns(load_qos_overrides(path)["/x"].deadline) == INFINITE_NS
