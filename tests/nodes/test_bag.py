"""``nao bag record|play|info|reindex`` between real processes over DDS.

One publisher run (helpers/bag_publisher.py: /tf_static latched + three streamed topics of
nao_msgs/sensor_msgs types, at least 1051 messages, their exact bytes kept) is recorded by three
recorders at once: A names the topics and is stopped with SIGINT, B records ``-a`` and is
stopped with SIGTERM, C records ``-a`` with small chunks and is SIGKILLed in the middle of
the second publishing phase (D, which starts late, is stopped with SIGHUP). The bags are
checked with rosbags (not our reader), then A is played into raw listeners
(helpers/bag_listener.py).
"""

from __future__ import annotations

import os
import pickle
import random
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml
from rosbags.interfaces import QosDurability, QosReliability
from rosbags.rosbag2 import Reader

from nao_bringup.bag.recovery import scan_mcap
from nao_bringup.bag.typedefs import TypeDefinitions

HELPERS = Path(__file__).parent / "helpers"
NAO = [sys.executable, "-m", "nao_bringup.cli.main"]
TIMEOUT = 60.0  # failure guard only
# A domain of our own (201-232, above the 1-200 conftest draws from), shared by all our
# processes.
ENV = {**os.environ, "ROS_DOMAIN_ID": str(random.SystemRandom().randint(201, 232)),
       "PYTHONUNBUFFERED": "1"}
TYPES = {"/tf_static": "tf2_msgs/msg/TFMessage",
         "/bag_test/foot_pressure": "nao_msgs/msg/FootPressure",
         "/bag_test/points": "sensor_msgs/msg/PointCloud2",
         "/bag_test/joint_states": "sensor_msgs/msg/JointState"}


class Proc:
    """A subprocess whose merged stdout/stderr is collected line by line in the background."""

    def __init__(self, args: list[str], cwd: Path) -> None:
        self.args = args
        self.popen = subprocess.Popen(args, cwd=cwd, env=ENV, stdout=subprocess.PIPE,
                                      stderr=subprocess.STDOUT, text=True)
        self.lines: list[str] = []
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        for line in self.popen.stdout:
            self.lines.append(line.rstrip("\n"))

    @property
    def output(self) -> str:
        return "\n".join(self.lines)

    def wait_for_line(self, text: str, timeout: float = TIMEOUT) -> None:
        deadline = time.monotonic() + timeout
        while not any(text in line for line in self.lines):
            assert self.popen.poll() is None or self._thread.is_alive(), \
                f"{self.args} exited ({self.popen.returncode}) before '{text}':\n{self.output}"
            assert time.monotonic() < deadline, f"no '{text}' from {self.args}:\n{self.output}"
            time.sleep(0.02)

    def stop(self, sig: int | None = None, timeout: float = TIMEOUT) -> int:
        if sig is not None and self.popen.poll() is None:
            self.popen.send_signal(sig)
        try:
            code = self.popen.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.popen.kill()
            self.popen.wait()
            raise AssertionError(f"{self.args} did not exit:\n{self.output}") from None
        self._thread.join(timeout=5)
        return code

    def kill_if_running(self) -> None:
        """SIGKILL (after a SIGCONT, for a stopped one) if it has not exited: the clean-up of a
        failed test, so that no process outlives it."""
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGCONT)
            self.popen.kill()


def nao(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([*NAO, *args], cwd=cwd, env=ENV, capture_output=True, text=True,
                          timeout=TIMEOUT)


def by_topic(bag: Path) -> dict[str, list[bytes]]:
    """Payloads per topic in time order, read with rosbags."""
    received: dict[str, list[bytes]] = {}
    with Reader(bag) as reader:
        for connection, _, data in reader.messages():
            received.setdefault(connection.topic, []).append(bytes(data))
    return received


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("bags")
    recorders = {
        "A": Proc([*NAO, "bag", "record", "-o", "A", *TYPES], cwd),
        "B": Proc([*NAO, "bag", "record", "-a", "-o", "B"], cwd),
        "C": Proc([*NAO, "bag", "record", "-a", "-o", "C", "--max-cache-size", "200000",
                   "--flush-interval", "0.3"], cwd),
        "E": Proc([*NAO, "bag", "record", "-a", "-o", "E", "--max-cache-size", "200000"], cwd),
    }
    publisher = Proc([sys.executable, str(HELPERS / "bag_publisher.py"), "--out", "pub.pkl",
                      "--subscribers", "4", "--linger", "2", "--until", "signalled"], cwd)
    try:
        publisher.wait_for_line("PHASE1_DONE")
        # D starts > 1 s after /tf_static was published: it can only get it as latched data
        recorders["D"] = Proc([*NAO, "bag", "record", "-o", "D", "/tf_static"], cwd)
        publisher.wait_for_line("PHASE2_START")
        time.sleep(0.3)  # C dies while messages are still streaming in
        recorders["C"].popen.send_signal(signal.SIGKILL)
        time.sleep(0.1)  # E is stopped by SIGINT while messages are still streaming in
        recorders["E"].popen.send_signal(signal.SIGINT)
        e_code = recorders["E"].stop()  # ended before the stream does, however slow it was
        (cwd / "signalled").touch()  # phase 2 streams on until now, however late we are
        assert publisher.stop() == 0, publisher.output
        codes = {"A": recorders["A"].stop(signal.SIGINT),
                 "B": recorders["B"].stop(signal.SIGTERM),
                 "C": recorders["C"].stop(),
                 "D": recorders["D"].stop(signal.SIGHUP),  # a closed terminal
                 "E": e_code}
    finally:
        for proc in (*recorders.values(), publisher):
            proc.kill_if_running()
    with (cwd / "pub.pkl").open("rb") as f:
        published = pickle.load(f)
    return {"cwd": cwd, "published": published, "codes": codes,
            "logs": {k: p.output for k, p in recorders.items()}}


def check_complete_bag(recording, name: str) -> None:
    bag = recording["cwd"] / name
    published = recording["published"]["topics"]
    assert recording["codes"][name] == 0, recording["logs"][name]
    assert "Traceback" not in recording["logs"][name], recording["logs"][name]
    assert "Recording..." in recording["logs"][name]
    assert "type hash" not in recording["logs"][name]  # installed hash == the one DDS announces
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    counts = {t["topic_metadata"]["name"]: t["message_count"]
              for t in info["topics_with_message_count"]}
    if counts != {t: len(v["messages"]) for t, v in published.items()}:  # which ones, then
        received = by_topic(bag)
        missing = {t: [i for i, m in enumerate(v["messages"]) if m not in received.get(t, [])]
                   for t, v in published.items()}
        raise AssertionError(f"{name}: counts {counts}; published messages missing (indices): "
                             f"{ {t: i for t, i in missing.items() if i} }")
    assert info["message_count"] == sum(counts.values()) >= 1000
    # rosbags reads the same counts, types, hashes and QoS, and byte-identical payloads
    types = TypeDefinitions()
    with Reader(bag) as reader:
        connections = {c.topic: c for c in reader.connections}
        assert {t: c.msgcount for t, c in connections.items()} == counts
        assert {t: c.msgtype for t, c in connections.items()} == TYPES
        for topic, connection in connections.items():
            assert connection.digest == types.get(TYPES[topic]).type_hash
        (latched,) = connections["/tf_static"].ext.offered_qos_profiles
        assert latched.durability == QosDurability.TRANSIENT_LOCAL
        assert latched.reliability == QosReliability.RELIABLE
        (points,) = connections["/bag_test/points"].ext.offered_qos_profiles
        assert points.durability == QosDurability.VOLATILE
        stamps = [t for _, t, _ in reader.messages()]
    assert stamps == sorted(stamps)
    assert abs(stamps[0] / 1e9 - time.time()) < 600  # receive time on the ROS (system) clock
    assert by_topic(bag) == {t: v["messages"] for t, v in published.items()}


def test_record_stopped_by_sigint_is_complete(recording):
    check_complete_bag(recording, "A")


def test_record_all_stopped_by_sigterm_is_complete(recording):
    # -a found the four topics as they appeared, and left /rosout and /parameter_events out
    check_complete_bag(recording, "B")


def test_record_stopped_by_sigint_while_messages_stream_is_readable(recording):
    """The signal only ends the spin loop: no write is cut in half (with rclpy's handlers its
    KeyboardInterrupt could land inside one and leave a sealed but unreadable chunk)."""
    bag = recording["cwd"] / "E"
    assert recording["codes"]["E"] == 0, recording["logs"]["E"]
    assert "Traceback" not in recording["logs"]["E"], recording["logs"]["E"]
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    counts = {t["topic_metadata"]["name"]: t["message_count"]
              for t in info["topics_with_message_count"]}
    received = by_topic(bag)  # rosbags reads every record
    assert {t: len(v) for t, v in received.items()} == {t: n for t, n in counts.items() if n}
    published = recording["published"]["topics"]
    streamed = [t for t in received if t != "/tf_static"]
    assert streamed and 0 < sum(len(received[t]) for t in streamed) < sum(
        len(published[t]["messages"]) for t in streamed)  # stopped in the middle
    for topic, messages in received.items():  # what it kept is what was sent, in order
        assert messages == published[topic]["messages"][:len(messages)], topic


def test_late_recorder_gets_latched_tf_static(recording):
    assert recording["codes"]["D"] == 0, recording["logs"]["D"]
    assert by_topic(recording["cwd"] / "D") == {
        "/tf_static": recording["published"]["topics"]["/tf_static"]["messages"]}


def test_sigkilled_recording_is_recovered_by_reindex(recording):
    cwd, bag = recording["cwd"], recording["cwd"] / "C"
    assert recording["codes"]["C"] == -signal.SIGKILL
    assert not (bag / "metadata.yaml").exists()
    info = nao("bag", "info", "C", cwd=cwd)
    assert info.returncode != 0
    assert info.stderr.strip().count("\n") == 0 and "nao bag reindex C" in info.stderr

    result = nao("bag", "reindex", "C", "--keep-original", cwd=cwd)
    assert result.returncode == 0, result.stderr
    assert "recovered" in result.stdout
    original = scan_mcap(bag / "C_0.mcap.orig")
    assert not original.complete and original.chunks >= 3  # chunks were on disk when killed

    published = recording["published"]
    recovered = by_topic(bag)
    assert set(recovered) == set(TYPES)
    for topic, sent in published["topics"].items():
        got = recovered[topic]
        assert got == sent["messages"][: len(got)], topic  # in order, byte-identical prefix
        # everything published before the pause (> flush interval) had reached the disk
        assert len(got) >= published["phase1"][topic], topic
    assert sum(map(len, recovered.values())) < sum(len(v["messages"])
                                                   for v in published["topics"].values())
    assert original.stats.message_count == sum(map(len, recovered.values()))
    summary = nao("bag", "info", "C", cwd=cwd)
    assert summary.returncode == 0 and "Topic: /tf_static" in summary.stdout


def test_play_is_byte_identical_latched_and_publishes_clock(recording, tmp_path):
    published = recording["published"]["topics"]
    bag = recording["cwd"] / "A"
    topic_args = [a for t, ty in TYPES.items()
                  for a in ("--topic", t, ty, str(len(published[t]["messages"])))]
    listener = Proc([sys.executable, str(HELPERS / "bag_listener.py"), "--out", "l1.pkl",
                     *topic_args, "--latched", "/tf_static", "--clock"], tmp_path)
    listener.wait_for_line("READY")
    player = Proc([*NAO, "bag", "play", str(bag), "--loop", "--clock", "50",
                   "--wait-for-subscribers", "30", "--delay", "1.5"], tmp_path)  # (matching)
    late = None
    try:
        listener.wait_for_line("GOT /tf_static")
        # subscribes after /tf_static was published: only transient_local can deliver it
        late = Proc([sys.executable, str(HELPERS / "bag_listener.py"), "--out", "l2.pkl",
                     "--topic", "/tf_static", TYPES["/tf_static"], "1",
                     "--latched", "/tf_static"], tmp_path)
        assert listener.stop() == 0, listener.output
        assert late.stop() == 0, late.output
        assert player.popen.poll() is None, "--loop must keep playing"
        assert player.stop(signal.SIGINT) == 0, player.output
    finally:
        for proc in (listener, player, late):
            if proc is not None:
                proc.kill_if_running()
    assert "Traceback" not in player.output, player.output
    with (tmp_path / "l1.pkl").open("rb") as f:
        first = pickle.load(f)
    with (tmp_path / "l2.pkl").open("rb") as f:
        second = pickle.load(f)
    # the first pass, complete and byte-identical (a few messages of the next pass may follow:
    # across topics DDS does not keep the order, and --loop restarts at once)
    assert {t: v[: len(published[t]["messages"])] for t, v in first["topics"].items()} == \
        {t: v["messages"] for t, v in published.items()}
    assert second["topics"]["/tf_static"][0] == published["/tf_static"]["messages"][0]
    clock = first["clock"]
    with Reader(bag) as reader:
        start, end = reader.start_time, reader.end_time
    # /clock follows bag time at 50 Hz; it only jumps back where --loop restarts the bag
    assert len(clock) >= 10
    assert sum(1 for a, b in zip(clock[:-1], clock[1:], strict=True) if b < a) <= 1
    assert start - 1e8 <= clock[0] <= start + 1e9
    assert all(start - 1e8 <= c <= end + 1e9 for c in clock)


def test_play_ends_by_itself(recording, tmp_path):
    result = nao("bag", "play", str(recording["cwd"] / "A"), "--topics", "/tf_static",
                 "--start-offset", "0", "-r", "4", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr


def test_play_remaps_a_topic(recording, tmp_path):
    """``--remap OLD:=NEW`` (ros2 bag play -m): the bag's /tf_static comes out on another
    topic, latched as recorded; a bad form or a topic the bag lacks is refused."""
    published = recording["published"]["topics"]["/tf_static"]["messages"]
    listener = Proc([sys.executable, str(HELPERS / "bag_listener.py"), "--out", "r.pkl",
                     "--topic", "/replayed/tf_static", TYPES["/tf_static"], "1",
                     "--latched", "/replayed/tf_static"], tmp_path)
    try:
        listener.wait_for_line("READY")
        played = nao("bag", "play", str(recording["cwd"] / "A"), "--topics", "/tf_static",
                     "-m", "tf_static:=/replayed/tf_static", "--wait-for-subscribers", "30",
                     cwd=tmp_path)
        assert played.returncode == 0, played.stderr
        assert "Publishing '/tf_static' as '/replayed/tf_static'" in played.stderr
        assert listener.stop() == 0, listener.output
    finally:
        listener.kill_if_running()
    with (tmp_path / "r.pkl").open("rb") as f:
        assert pickle.load(f)["topics"]["/replayed/tf_static"] == published[:1]
    bad = nao("bag", "play", str(recording["cwd"] / "A"), "-m", "/tf_static", cwd=tmp_path)
    assert bad.returncode == 2 and "is not OLD:=NEW" in bad.stderr
    bad = nao("bag", "play", str(recording["cwd"] / "A"), "-m", "/tf_static:=/my topic",
              cwd=tmp_path)
    assert bad.returncode == 2 and "'/my topic' is not a valid topic name" in bad.stderr
    assert "Traceback" not in bad.stderr
    absent = nao("bag", "play", str(recording["cwd"] / "A"), "-m", "/nope:=/x", cwd=tmp_path)
    assert absent.returncode == 1 and "--remap: topics not in the bag: /nope" in absent.stderr
    assert len(absent.stderr.strip().splitlines()) == 1, absent.stderr


def test_record_max_duration_closes_the_bag(tmp_path):
    result = nao("bag", "record", "-a", "-o", "D", "--max-duration", "1", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    info = nao("bag", "info", "D", cwd=tmp_path)
    assert info.returncode == 0 and "Messages:          0" in info.stdout
    # a named topic that never appears (a typo) is reported, not silently missing
    typo = nao("bag", "record", "/odmo", "-o", "E", "--max-duration", "1", cwd=tmp_path)
    assert typo.returncode == 0, typo.stderr
    assert "Topic '/odmo' was named but never had a publisher" in typo.stderr


@pytest.mark.parametrize("verb", ["info", "play", "reindex"])
def test_missing_or_corrupt_bag_fails_with_one_line(tmp_path, verb):
    missing = nao("bag", verb, "no_such_bag", cwd=tmp_path)
    corrupt_dir = tmp_path / "corrupt"
    corrupt_dir.mkdir()
    (corrupt_dir / "corrupt_0.mcap").write_bytes(b"\x89MCAP0\r\n" + os.urandom(300))
    if verb != "reindex":
        (corrupt_dir / "metadata.yaml").write_text("rosbag2_bagfile_information:\n  version: [")
    corrupt = nao("bag", verb, "corrupt", cwd=tmp_path)
    for result in (missing, corrupt):
        assert result.returncode != 0
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("nao bag: error: "), result.stderr


def test_play_skips_a_topic_whose_type_is_not_installed(tmp_path):
    """rosbag2 ignores such a topic and plays the rest; asked for by name, it is an error."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    with Writer(tmp_path / "mixed", version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        known = writer.add_connection("/known", "std_msgs/msg/String", typestore=store)
        alien = writer.add_connection("/alien", "no_such_pkg/msg/Nope", msgdef="string data",
                                      rihs01="RIHS01_" + "0" * 64)
        for i in range(3):
            raw = store.serialize_cdr(store.types["std_msgs/msg/String"](data=f"m{i}"),
                                      "std_msgs/msg/String")
            writer.write(known, 1_000_000_000 + i * 10_000_000, raw)
            writer.write(alien, 1_000_000_001 + i * 10_000_000, raw)
    played = nao("bag", "play", "mixed", cwd=tmp_path)
    assert played.returncode == 0, played.stderr
    assert "ignoring topic '/alien'" in played.stderr and "Traceback" not in played.stderr
    assert "Publishing '/known'" in played.stderr + played.stdout
    named = nao("bag", "play", "mixed", "--topics", "/alien", cwd=tmp_path)
    assert named.returncode != 0 and "no_such_pkg/msg/Nope" in named.stderr
    assert len(named.stderr.strip().splitlines()) == 1, named.stderr


def stamp_lags(bag: Path) -> list[int]:
    """Bag time - header stamp [ns] of each /bag_test/stamped message of ``bag``."""
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import Header

    lags = []
    with Reader(bag) as reader:
        for connection, log_time, data in reader.messages():
            if connection.topic == "/bag_test/stamped":
                header = deserialize_message(bytes(data), Header)
                lags.append(log_time - (header.stamp.sec * 10**9 + header.stamp.nanosec))
    return lags


def test_sim_time_stamps_stay_with_the_clock_when_the_recorder_is_starved(tmp_path):
    """With --use-sim-time every message is stamped with the /clock of its own tick, also
    after the recorder was stopped (SIGSTOP) for 0.4 s while ticks went on: rclpy's time
    source keeps only the newest /clock, which stamped the queued messages up to 0.4 s late."""
    recorder = Proc([*NAO, "bag", "record", "-o", "S", "--use-sim-time", "/clock",
                     "/bag_test/stamped"], tmp_path)
    publisher = Proc([sys.executable, str(HELPERS / "bag_clock_publisher.py"),
                      "--ticks", "300"], tmp_path)
    try:
        publisher.wait_for_line("TICK 100")
        recorder.popen.send_signal(signal.SIGSTOP)
        time.sleep(0.4)
        recorder.popen.send_signal(signal.SIGCONT)
        publisher.wait_for_line("DONE")
        assert publisher.stop() == 0, publisher.output
        assert recorder.stop(signal.SIGINT) == 0, recorder.output
    finally:
        for proc in (recorder, publisher):
            proc.kill_if_running()
    lags = stamp_lags(tmp_path / "S")
    assert len(lags) == 300
    assert max(abs(lag) for lag in lags) <= 10_000_000, sorted(lags)[-5:]  # one tick at most


def test_sim_time_stamps_stay_with_the_clock_when_the_clock_ran_before_the_data(tmp_path):
    """Recording a simulation that already ticks: the recorder's /clock subscription exists
    before it discovers the data topic, so /clock queues up meanwhile. Stamping each message
    with the /clock taken in the same round put them up to 2.5 s early (a user's trial); each
    is now stamped with the /clock received before it."""
    publisher = Proc([sys.executable, str(HELPERS / "bag_clock_publisher.py"),
                      "--ticks", "4000", "--subscribers", "0", "--wall-tick", "0.001"],
                     tmp_path)  # 10x real time: the recorder's executor can not catch up
    recorder = None
    try:
        publisher.wait_for_line("TICK 50")
        recorder = Proc([*NAO, "bag", "record", "-o", "C", "--use-sim-time", "/clock",
                         "/bag_test/stamped"], tmp_path)
        publisher.wait_for_line("DONE")
        assert publisher.stop() == 0, publisher.output
        assert recorder.stop(signal.SIGINT) == 0, recorder.output
    finally:
        for proc in (recorder, publisher):
            if proc is not None:
                proc.kill_if_running()
    lags = stamp_lags(tmp_path / "C")
    assert len(lags) >= 500, len(lags)  # (the recorder joined late; its start takes ~1-2 s)
    assert max(abs(lag) for lag in lags) <= 10_000_000, sorted(lags)[:5] + sorted(lags)[-5:]


def test_sim_time_recording_holds_messages_until_the_first_clock(tmp_path):
    """Recording a simulation that already runs: its latched topics arrive before any /clock,
    when sim time is still 0; stamped 0 they started the bag at 0, 100 s before the rest."""
    recorder = Proc([*NAO, "bag", "record", "-o", "L", "--use-sim-time", "/clock",
                     "/bag_test/stamped", "/bag_test/latched"], tmp_path)
    publisher = Proc([sys.executable, str(HELPERS / "bag_clock_publisher.py"), "--ticks", "50",
                      "--first-tick", "10000", "--latched"], tmp_path)
    try:
        publisher.wait_for_line("DONE")
        assert publisher.stop() == 0, publisher.output
        assert recorder.stop(signal.SIGINT) == 0, recorder.output
    finally:
        for proc in (recorder, publisher):
            proc.kill_if_running()
    stamps: dict[str, list[int]] = {}
    with Reader(tmp_path / "L") as reader:
        for connection, log_time, _ in reader.messages():
            stamps.setdefault(connection.topic, []).append(log_time)
    assert len(stamps["/bag_test/latched"]) == 1 and len(stamps["/bag_test/stamped"]) == 50
    assert min(min(v) for v in stamps.values()) >= 100 * 10**9  # the first /clock, not 0
    assert stamps["/bag_test/latched"][0] <= min(stamps["/bag_test/stamped"])


def corrupt_second_chunk(tmp_path: Path) -> Path:
    """A copy of bags/stand_tf with 16 bytes flipped inside its second chunk."""
    import shutil

    from mcap.reader import make_reader

    bag = tmp_path / "flipped"
    shutil.copytree(Path(__file__).parents[2] / "bags" / "stand_tf", bag)
    (mcap,) = bag.glob("*.mcap")
    with mcap.open("rb") as f:
        chunks = sorted(make_reader(f).get_summary().chunk_indexes,
                        key=lambda c: c.chunk_start_offset)
    assert len(chunks) >= 2
    data = bytearray(mcap.read_bytes())
    middle = chunks[1].chunk_start_offset + chunks[1].chunk_length // 2
    data[middle:middle + 16] = bytes(b ^ 0xFF for b in data[middle:middle + 16])
    mcap.write_bytes(bytes(data))
    return bag


def test_a_corrupt_chunk_is_one_error_line_after_the_readable_messages(tmp_path):
    from nao_bringup.bag.reader import BagError, read_messages

    bag = corrupt_second_chunk(tmp_path)
    read = []
    with pytest.raises(BagError, match="is corrupt after t = .* `nao bag reindex`"):
        for message in read_messages(bag):
            read.append(message)
    assert len(read) > 100  # the first chunk's messages came out
    played = nao("bag", "play", str(bag), "--rate", "100", cwd=tmp_path)
    assert played.returncode != 0
    errors = [line for line in played.stderr.splitlines() if "error" in line.lower()]
    assert len(errors) == 1 and errors[0].startswith("nao bag: error: "), played.stderr
    assert "corrupt after t =" in errors[0] and "Traceback" not in played.stderr
