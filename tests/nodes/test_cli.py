"""The ``nao`` CLI graph verbs against real nodes over real DDS, all as subprocesses.

A helper talker (topics, services, parameters) and a listener run for the whole module;
each test runs ``nao ...`` the way a user does and checks its output and exit code.
"""

from __future__ import annotations

import argparse
import functools
import os
import queue
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import yaml

HELPERS = Path(__file__).resolve().parent / "helpers"
TALKER_RATE_HZ = 20.0
NAO = shutil.which("nao", path=str(Path(sys.executable).parent)) or shutil.which("nao")


class HelperProcess:
    """A helper node subprocess whose stdout lines are collected by a reader thread."""

    def __init__(self, args: list[str]) -> None:
        self.process = subprocess.Popen(
            args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env={**os.environ, "PYTHONUNBUFFERED": "1"})
        self.lines: queue.Queue[str] = queue.Queue()
        self.seen: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.process.stdout:
            self.lines.put(line.rstrip("\n"))

    def wait_for_line(self, pattern: str, timeout: float) -> str:
        """The first stdout line (also among lines seen before) matching ``pattern``."""
        regex = re.compile(pattern)
        for line in self.seen:
            if regex.search(line):
                return line
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=max(0.01, deadline - time.monotonic()))
            except queue.Empty:
                break
            self.seen.append(line)
            if regex.search(line):
                return line
        raise AssertionError(f"no line matching {pattern!r} within {timeout} s; "
                             f"seen: {self.seen[-5:]}")

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=5)
        self.process.stderr.close()


def start_helper(script: str, *args: str) -> HelperProcess:
    helper = HelperProcess([sys.executable, str(HELPERS / script), *args])
    try:
        helper.wait_for_line("^ready$", timeout=20)
    except BaseException:
        helper.stop()
        raise
    return helper


@pytest.fixture(scope="module")
def talker() -> Iterator[HelperProcess]:
    helper = start_helper("cli_talker_node.py", "--rate", str(TALKER_RATE_HZ))
    yield helper
    helper.stop()


@pytest.fixture(scope="module")
def listener() -> Iterator[HelperProcess]:
    helper = start_helper("cli_listener_node.py")
    yield helper
    helper.stop()


def nao(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    assert NAO, "the nao entry point is not installed in the venv"
    return subprocess.run([NAO, *args], capture_output=True, text=True, timeout=timeout)


# Failure guards for the commands expected to succeed: the CLI's default waits (5 s for a
# node, service or topic to appear) are a user's, and each `nao` call is a new DDS participant
# that a loaded 2-core host may discover late (peers can answer only at their 3 s
# announcement); the waits end as soon as the peer is there, and commands that give their own
# limit keep it. (Listings spin a fixed time, so they are not stretched here.)
GUARDS = {"--timeout": "30", "--max-wait-time-secs": "30"}


@functools.cache
def _cli_parser() -> argparse.ArgumentParser:
    from nao_bringup.cli.main import build_parser

    return build_parser()


def _options(args: tuple[str, ...]) -> set[str]:
    """The option strings the ``nao`` subcommand of ``args`` (verb, and sub-verb) takes."""
    parser = _cli_parser()
    for word in args[:2]:
        sub = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)),
                   None)
        if sub is None or word not in sub.choices:
            break
        parser = sub.choices[word]
    return {s for a in parser._actions for s in a.option_strings}


def guarded(args: tuple[str, ...]) -> tuple[str, ...]:
    accepted = _options(args)
    extra = [part for option, value in GUARDS.items()
             if option in accepted and option not in args for part in (option, value)]
    return (*args, *extra)


def ok(*args: str, timeout: float = 60.0) -> str:
    result = nao(*guarded(args), timeout=timeout)
    assert result.returncode == 0, f"nao {' '.join(args)}: {result.stderr}"
    assert "Traceback" not in result.stderr, result.stderr
    return result.stdout


# Listings spin a fixed discovery time (3.2 s: Fast DDS announces every 3 s). Run two or three
# at once beside the helpers on a loaded 2-core machine, they did not always see every peer
# within it (fresh clones' CI runs: the action server once, the talker in `node list` once), so
# the listings started together with ok_all wait this long.
CONCURRENT_SPIN_TIME = "8"


def ok_all(*commands: tuple[str, ...]) -> list[str]:
    """Run independent ``nao`` commands at once (each mostly waits for discovery)."""
    with ThreadPoolExecutor(max_workers=len(commands)) as pool:
        return list(pool.map(lambda command: ok(*command), commands))


def yaml_documents(text: str) -> list:
    return [doc for doc in yaml.safe_load_all(text) if doc is not None]


# ------------------------------------------------------------------------------ topics


def test_topic_list_shows_the_talkers_topics(talker):
    lines = ok("topic", "list", "-t").splitlines()
    assert "/chatter [std_msgs/msg/String]" in lines
    assert "/foot_pressure [nao_msgs/msg/FootPressure]" in lines


def test_topic_info_and_type(talker):
    out = ok("topic", "info", "/foot_pressure", "-v")
    assert "Type: nao_msgs/msg/FootPressure" in out
    assert "Publisher count: 1" in out
    assert "Node name: cli_test_talker" in out
    assert "Reliability: RELIABLE" in out
    assert ok("topic", "type", "chatter").split() == ["std_msgs/msg/String"]


def test_topic_echo_once_prints_the_published_message(talker):
    docs = yaml_documents(ok("topic", "echo", "/chatter", "--once"))
    assert len(docs) == 1
    assert re.fullmatch(r"hello \d+", docs[0]["data"])


def test_topic_echo_nao_msgs_fixed_arrays_and_field(talker):
    doc = yaml_documents(ok("topic", "echo", "/foot_pressure", "--once", "--timeout", "10"))[0]
    assert doc["left"] == [1.0, 2.0, 3.0, 4.0]
    assert doc["header"]["frame_id"] == "l_sole"
    assert doc["left_contact"] is True
    field = ok("topic", "echo", "/foot_pressure", "nao_msgs/msg/FootPressure", "--once",
               "--field", "left_total", "--qos-reliability", "best_effort")
    assert field.splitlines()[0] == "10.0"


def test_topic_pub_once_reaches_a_listener(listener):
    out = ok("topic", "pub", "--once", "/cli_pub", "std_msgs/msg/String", "{data: from-cli}")
    assert "publishing #1: std_msgs.msg.String(data='from-cli')" in out
    listener.wait_for_line(r"^received: from-cli$", timeout=10)


def test_topic_pub_nested_sequence_of_messages(listener):
    values = ("{planner: astar, header: auto, steps: [{foot: 1, pose: {position: {x: 0.1}}},"
              " {foot: 0, pose: {position: {x: 0.2}}}]}")
    ok("topic", "pub", "-t", "1", "-p", "0", "/cli_plan", "nao_msgs/msg/FootstepPlan", values)
    listener.wait_for_line(r"^plan: astar feet=\[1, 0\] x=\[0\.1, 0\.2\]$", timeout=10)


def test_topic_hz_and_bw_report_rate_and_bandwidth(talker):
    hz, bw = ok_all(("topic", "hz", "/chatter", "--count", "2"),
                    ("topic", "bw", "/foot_pressure", "--count", "2"))
    rates = [float(m) for m in re.findall(r"^average rate: ([0-9.]+)$", hz, re.MULTILINE)]
    assert rates, hz
    # --count counts the reports from the first message on (a second each)
    lines = re.findall(r"^(average rate|no new messages)", hz, re.MULTILINE)
    while lines and lines[0] == "no new messages":  # before (or right at) the first message
        lines.pop(0)
    assert lines == ["average rate", "average rate"], hz
    assert 0.5 * TALKER_RATE_HZ < rates[-1] < 1.5 * TALKER_RATE_HZ
    assert bw.startswith("Subscribed to [/foot_pressure]\n")
    reports = re.findall(r"^([0-9.]+) (B|KB)/s from (\d+) messages$", bw, re.MULTILINE)
    assert reports, bw
    value, unit, count = reports[-1]
    bytes_per_second = float(value) * (1000 if unit == "KB" else 1)
    # FootPressure in CDR is well over 100 bytes, at 20 Hz: at least 1 KB/s.
    assert int(count) >= 2 and bytes_per_second > 1000


def test_topic_hz_count_counts_measurements_on_a_slow_topic():
    """At 0.7 Hz most one-second reports hold at most one new message. --count 1 must wait
    for a measured rate (it ended on the first "no new messages" after a message came)."""
    publisher = subprocess.Popen([NAO, "topic", "pub", "-r", "0.7", "-p", "0", "/cli_slow",
                                  "std_msgs/msg/String", "{data: slow}"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        hz = ok("topic", "hz", "/cli_slow", "--count", "1", "--timeout", "30", timeout=90)
    finally:
        publisher.send_signal(signal.SIGINT)
        _, err = publisher.communicate(timeout=30)
    assert "Traceback" not in err, err
    rates = [float(m) for m in re.findall(r"^average rate: ([0-9.]+)$", hz, re.MULTILINE)]
    assert len(rates) == 1, hz
    assert hz.rstrip().splitlines()[-2].startswith("average rate"), hz
    assert 0.4 < rates[0] < 1.0, hz


def test_topic_hz_of_a_silent_topic_ends_with_an_error(talker):
    # without --count it measured for ever; now no first message within --timeout ends it
    result = nao("topic", "hz", "/silent", "--timeout", "10", timeout=60)
    assert result.returncode == 1, result.stdout
    assert "no message received on '/silent'" in result.stderr
    assert "Traceback" not in result.stderr


def test_topic_echo_stops_cleanly_on_sigint(talker):
    echo = HelperProcess([NAO, "topic", "echo", "/chatter"])
    try:
        echo.wait_for_line(r"^data: hello \d+$", timeout=15)
        echo.process.send_signal(signal.SIGINT)
        returncode = echo.process.wait(timeout=10)
        stderr = echo.process.stderr.read()
    finally:
        echo.stop()
    assert returncode == 0, stderr
    assert "Traceback" not in stderr


# ------------------------------------------------------------------------------ services


def test_service_list_and_type(talker):
    listing, service_type = ok_all(("service", "list", "-t", "--spin-time", CONCURRENT_SPIN_TIME),
                                   ("service", "type", "/basic_types"))
    lines = listing.splitlines()
    assert "/set_flag [std_srvs/srv/SetBool]" in lines
    assert "/cli_test_talker/get_parameters [rcl_interfaces/srv/GetParameters]" in lines
    assert service_type.strip() == "test_msgs/srv/BasicTypes"


def test_topic_and_service_find_by_type(talker):
    spin = ("--spin-time", CONCURRENT_SPIN_TIME)
    topics, services, count = ok_all(("topic", "find", "std_msgs/msg/String", *spin),
                                     ("service", "find", "std_srvs/srv/SetBool", *spin),
                                     ("topic", "find", "nao_msgs/FootPressure", "-c", *spin))
    assert "/chatter" in topics.split() and "/foot_pressure" not in topics.split()
    assert services.split() == ["/set_flag"]
    assert count.strip() == "1"


def test_service_call_returns_the_computed_response(talker):
    out = ok("service", "call", "/basic_types", "test_msgs/srv/BasicTypes",
             "{int64_value: 40, int32_value: 2, string_value: abc, float64_value: 1.25}")
    assert "requester: making request: test_msgs.srv.BasicTypes_Request(" in out
    response = yaml.safe_load(out.split("response:\n", 1)[1])
    assert response["int64_value"] == 42
    assert response["string_value"] == "ABC"
    assert response["float64_value"] == 2.5
    assert response["bool_value"] is True


def test_service_call_set_bool(talker):
    out = ok("service", "call", "/set_flag", "std_srvs/srv/SetBool", "{data: true}")
    response = yaml.safe_load(out.split("response:\n", 1)[1])
    assert response == {"success": True, "message": "flag set to True"}


def test_service_call_with_the_wrong_type_names_the_right_one(talker):
    # the answer comes as soon as the service is discovered (which can take 8 s under load)
    result = nao("service", "call", "/set_flag", "std_srvs/srv/Trigger", "--timeout", "15")
    assert result.returncode != 0
    assert "service '/set_flag' is std_srvs/srv/SetBool, not std_srvs/srv/Trigger" in \
        result.stderr, result.stderr


# ------------------------------------------------------------------------------ params


def test_param_list_get_set_dump(talker):
    node = "/cli_test_talker"
    names, name, limits, set_gain = ok_all(
        ("param", "list", node), ("param", "get", node, "robot_name"),
        ("param", "get", node, "limits", "--hide-type"), ("param", "set", node, "gain", "2.5"))
    assert {"gain", "robot_name", "enabled", "limits", "nested.depth"} <= set(names.split())
    assert name.strip() == "String value is: nao"
    assert limits.strip() == "[1, 2, 3]"
    assert "Set parameter successful" in set_gain
    gain, dump_text = ok_all(("param", "get", node, "gain"), ("param", "dump", node))
    assert gain.strip() == "Double value is: 2.5"
    # an undeclared parameter: ros2 param get's answer and exit code 0
    assert ok("param", "get", node, "no_such_parameter").strip() == "Parameter not set."
    dump = yaml.safe_load(dump_text)
    parameters = dump[node]["ros__parameters"]
    assert parameters["gain"] == 2.5
    assert parameters["nested"] == {"depth": 7}
    assert parameters["enabled"] is True


def test_param_set_with_wrong_type_fails(talker):
    result = nao("param", "set", "/cli_test_talker", "enabled", "not-a-bool")
    assert result.returncode != 0
    assert "setting parameter 'enabled' failed" in result.stderr


def test_param_describe_names_an_undeclared_parameter(talker):
    described = ok("param", "describe", "/cli_test_talker", "gain")
    assert "Parameter name: gain" in described and "Type: double" in described
    result = nao("param", "describe", "/cli_test_talker", "gain", "nope")
    assert result.returncode != 0 and result.stdout == ""  # ros2cli prints nothing either
    assert "parameter not declared on the node: nope" in result.stderr, result.stderr


# ------------------------------------------------------------------------------ nodes


def test_node_list_and_info(talker, listener):
    node_list, info, listener_info = ok_all(
        ("node", "list", "--spin-time", CONCURRENT_SPIN_TIME), ("node", "info", "/cli_test_talker"),
        ("node", "info", "cli_test_listener"))
    names = node_list.split()
    assert "/cli_test_talker" in names and "/cli_test_listener" in names
    assert not any(name.startswith("/_") for name in names)  # CLI nodes are hidden
    publishers = info.split("  Publishers:\n", 1)[1].split("  Service Servers:")[0]
    assert "    /chatter: std_msgs/msg/String" in publishers
    assert "    /set_flag: std_srvs/srv/SetBool" in info
    subscribers = listener_info.split("  Subscribers:\n", 1)[1].split("  Publishers:")[0]
    assert "    /cli_plan: nao_msgs/msg/FootstepPlan" in subscribers


# ------------------------------------------------------------------------------ interfaces


def test_interface_show_lists_the_constants():
    lines = ok("interface", "show", "nao_msgs/msg/Footstep").splitlines()
    assert "uint8 LEFT=0" in lines and "uint8 RIGHT=1" in lines
    assert "geometry_msgs/Pose pose" in lines and "\tPoint position" in lines


def test_interface_list_and_proto():
    out = ok("interface", "list", "-m")
    assert out.startswith("Messages:\n")
    assert "    nao_msgs/msg/FootstepPlan" in out.splitlines()
    assert "Services:" not in out
    assert "    std_srvs/srv/SetBool" in ok("interface", "list").splitlines()
    # as ros2 interface proto: quoted by default (a YAML string of the prototype)
    quoted = ok("interface", "proto", "geometry_msgs/msg/Point")
    assert quoted == '"x: 0.0\ny: 0.0\nz: 0.0\n"\n'
    bare = ok("interface", "proto", "std_srvs/srv/SetBool", "--no-quotes")
    assert yaml.safe_load(bare) == {"data": False}


# ------------------------------------------------------------------------------ actions


@pytest.fixture(scope="module")
def action_server() -> Iterator[HelperProcess]:
    helper = start_helper("cli_action_server_node.py")
    yield helper
    helper.stop()


def test_action_list_type_and_info(action_server):
    spin = ("--spin-time", CONCURRENT_SPIN_TIME)
    listing, typed, info = ok_all(("action", "list", "-t", *spin),
                                  ("action", "type", "/cli_fibonacci"),
                                  ("action", "info", "/cli_fibonacci", "-t", *spin))
    assert "/cli_fibonacci [test_msgs/action/Fibonacci]" in listing.splitlines()
    assert typed.strip() == "test_msgs/action/Fibonacci"
    assert "Action servers: 1" in info
    assert "    /cli_test_action_server [test_msgs/action/Fibonacci]" in info.splitlines()


def test_action_send_goal_prints_feedback_and_result(action_server):
    out = ok("action", "send_goal", "/cli_fibonacci", "test_msgs/action/Fibonacci",
             "{order: 5}", "-f")
    assert "Goal accepted with ID: " in out
    assert out.count("Feedback:") >= 3  # terms 2..5, one every 0.2 s
    last_feedback = out.rsplit("Feedback:\n", 1)[1].split("Result:", 1)[0]
    assert yaml.safe_load(last_feedback) == {"sequence": [0, 1, 1, 2, 3, 5]}
    result = out.split("Result:\n", 1)[1].split("Goal finished", 1)[0]
    assert yaml.safe_load(result) == {"sequence": [0, 1, 1, 2, 3, 5]}
    assert out.rstrip().endswith("Goal finished with status: SUCCEEDED")
    aborted = nao("action", "send_goal", "/cli_fibonacci", "test_msgs/action/Fibonacci",
                  "{order: -1}")
    assert aborted.returncode == 1 and "Goal finished with status: ABORTED" in aborted.stdout
    rejected = nao("action", "send_goal", "/cli_fibonacci", "test_msgs/action/Fibonacci",
                   "{order: 50}")
    assert rejected.returncode == 1 and "Goal was rejected." in rejected.stdout


def test_output_into_a_pipe_that_closes_early_is_not_a_traceback():
    """``nao interface list | head -3``: the reader leaves after three lines."""
    pipeline = subprocess.run(f"'{NAO}' interface list | head -3", shell=True,
                              capture_output=True, text=True, timeout=60)
    assert len(pipeline.stdout.splitlines()) == 3
    assert pipeline.stderr == "", pipeline.stderr


def test_ctrl_c_during_send_goal_cancels_the_goal(action_server):
    """ros2cli cancels the goal on Ctrl-C; leaving it running (a walk!) and exiting 0 was wrong."""
    client = subprocess.Popen([NAO, "action", "send_goal", "/cli_fibonacci",
                               "test_msgs/action/Fibonacci", "{order: 40}", "-f"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(client.stdout), daemon=True)
    reader.start()
    deadline = time.monotonic() + 60.0
    while sum("Feedback:" in line for line in lines) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    client.send_signal(signal.SIGINT)
    client.wait(timeout=30)
    reader.join(5)
    out, err = "".join(lines), client.stderr.read()
    assert client.returncode == 130, out + err
    assert "Canceling goal..." in out and "Goal finished with status: CANCELED" in out, out
    assert "Traceback" not in err, err
    assert action_server.wait_for_line("canceled", 10.0)


def test_the_demo_talker_takes_parameters_while_it_runs():
    """`nao param set` on the demo talker changes what it does (it used to report success and
    keep its start values); a rate it can not use is refused with the reason."""
    talker = subprocess.Popen([sys.executable, "-m", "nao_bringup.demo.talker_node",
                               "--ros-args", "-r", "__node:=cli_demo_talker",
                               "-r", "chatter:=/cli_demo_chatter", "-p", "rate:=20.0"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        ok("param", "set", "/cli_demo_talker", "message", "Changed", timeout=60)
        echoed = ok("topic", "echo", "/cli_demo_chatter", "std_msgs/msg/String", "--once",
                    "--timeout", "20")
        assert "Changed: " in echoed, echoed
        refused = nao("param", "set", "/cli_demo_talker", "rate", "-1.0")
        assert refused.returncode == 1 and "rate must be > 0 Hz, got -1.0" in refused.stderr
        integer = nao("param", "set", "/cli_demo_talker", "rate", "5")  # as ros2 param: a type
        assert integer.returncode == 1 and "(write 5.0 for a double)" in integer.stderr
        ok("param", "set", "/cli_demo_talker", "rate", "5.0")
        assert ok("param", "get", "/cli_demo_talker", "rate").strip().endswith("5.0")
    finally:
        talker.send_signal(signal.SIGINT)
        try:
            talker.wait(timeout=10)
        except subprocess.TimeoutExpired:
            talker.kill()
            talker.wait(timeout=10)


def test_send_goal_ends_when_its_server_goes_away(tmp_path):
    """A server that dies mid-goal leaves no result to wait for: exit 1 and the reason, not a
    hang (the walking node stopped under a waiting `send_goal`, in a user's trial)."""
    # its own action name: the module's server (the fixture) serves /cli_fibonacci
    server = start_helper("cli_action_server_node.py", "cli_fibonacci_lost")
    client = subprocess.Popen([NAO, "action", "send_goal", "/cli_fibonacci_lost",
                               "test_msgs/action/Fibonacci", "{order: 40}", "-f"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for line in client.stdout:  # the goal runs: its feedback streams
            if "Feedback:" in line:
                break
        server.stop()
        _, err = client.communicate(timeout=30)
    finally:
        if client.poll() is None:
            client.kill()
            client.communicate(timeout=10)
    assert client.returncode == 1, err
    assert "went away while the goal was running" in err and "Traceback" not in err, err


def test_ctrl_c_while_send_goal_waits_for_its_server_exits_130():
    waiting = subprocess.Popen([NAO, "action", "send_goal", "/cli_nobody_serves",
                                "test_msgs/action/Fibonacci", "{order: 3}", "--timeout", "60"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # SIGINT once it waits for the server (not while Python still imports rclpy)
    assert "Waiting for an action server" in waiting.stdout.readline()
    waiting.send_signal(signal.SIGINT)
    _, err = waiting.communicate(timeout=30)
    assert waiting.returncode == 130, err  # interrupted, not a success (it was 0)
    assert "Traceback" not in err, err


def test_ctrl_c_while_a_service_call_waits_exits_130():
    call = subprocess.Popen([NAO, "service", "call", "/cli_nobody_serves", "std_srvs/srv/Trigger",
                             "--timeout", "60"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    # SIGINT once it waits for the service (its notice comes after a first wait)
    assert "waiting for service" in call.stdout.readline()
    call.send_signal(signal.SIGINT)
    _, err = call.communicate(timeout=30)
    assert call.returncode == 130, err  # interrupted, not a success (it was 0)
    assert "Traceback" not in err, err


# ------------------------------------------------------------------------------ errors


def test_param_load_refuses_unreadable_files_in_one_line(tmp_path):
    """The file is read before any node is asked (a non-UTF-8 file was a traceback)."""
    (tmp_path / "binary.yaml").write_bytes(b"\xff\xfe\x00bad")
    (tmp_path / "broken.yaml").write_text("talker:\n  ros__parameters: {rate: [1,\n")
    (tmp_path / "null.yaml").write_text("talker:\n  ros__parameters:\n    rate:\n")
    for name, message in (("binary.yaml", "not a UTF-8 text file"),
                          ("broken.yaml", "broken.yaml':3:1: expected the node content"),
                          ("null.yaml", "parameter 'rate' has no value (null)")):
        result = nao("param", "load", "/talker", str(tmp_path / name))
        lines = result.stderr.strip().splitlines()
        assert result.returncode != 0 and len(lines) == 1, result.stderr
        assert lines[0].startswith("nao param: error: ") and message in lines[0], lines[0]


@pytest.mark.parametrize(("args", "message"), [
    (["topic", "pub", "/x", "std_msgs/msg/String", "{data: [}"], "malformed YAML"),
    (["topic", "pub", "/x", "nao_msgs/msg/FootPressure", "{left: [1, 2]}"], "exactly 4"),
    (["topic", "pub", "/x", "std_msgs/msg/String", "{dat: a}"], "has no field 'dat'"),
    (["topic", "pub", "/x", "std_msgs/msg/NoSuchType"], "unknown msg type"),
    (["topic", "echo", "/x", "no_such_pkg/msg/T"], "unknown msg type"),
    (["topic", "echo", "/no_such_topic", "--timeout", "1"], "does not appear"),
    (["topic", "info", "/no_such_topic", "--timeout", "1"], "unknown topic"),
    (["service", "call", "/no_such_service", "std_srvs/srv/SetBool", "--timeout", "1"],
     "not available"),
    (["service", "call", "/x", "std_srvs/srv/SetBool", "{data: [}"], "malformed YAML"),
    (["param", "get", "/no_such_node", "gain", "--timeout", "1"], "not found"),
    (["node", "info", "/no_such_node", "--timeout", "1"], "unable to find node"),
    (["interface", "show", "nao_msgs/msg/NoSuchType"], "unknown"),
    (["action", "send_goal", "/no_such_action", "test_msgs/action/Fibonacci", "--timeout",
      "1"], "not available"),
    (["action", "send_goal", "/x", "test_msgs/action/Fibonacci", "{order: [}"],
     "malformed YAML"),
    (["action", "send_goal", "/x", "test_msgs/action/NoSuch"], "unknown"),
    (["action", "type", "/no_such_action", "--timeout", "1"], "unknown action"),
    # a type of the wrong kind, values that are not a mapping (these raised tracebacks)
    (["service", "call", "/x", "std_msgs/msg/String"], "is a message type, not a service"),
    (["action", "send_goal", "/x", "std_msgs/msg/String"], "is a message type, not an action"),
    (["topic", "pub", "/x", "std_srvs/srv/SetBool"], "is a service type, not a message"),
    (["topic", "pub", "/x", "geometry_msgs/msg/Twist", "0"], "expected a mapping"),
    (["topic", "pub", "/x", "geometry_msgs/msg/Twist", "[]"], "expected a mapping"),
    (["param", "set", "/no_such_node", "rate", "99999999999999999999"], "64-bit range"),
])
def test_user_errors_give_one_line_and_nonzero_exit(args, message):
    result = nao(*args)
    assert result.returncode != 0
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"nao {args[0]}: error: ") and message in lines[0], lines[0]
