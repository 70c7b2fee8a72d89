"""The orchestrator over real DDS: ``nao up`` as a subprocess and the Python API in-process.

Nodes are the demo nodes of nao_bringup.demo (real rclpy processes). Processes are tracked by
walking /proc from the orchestrator's pid, so "no orphans" is checked independently of what
the orchestrator itself reports. Timeouts below are failure guards, not measurements.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections import defaultdict
from pathlib import Path

import pytest
import rclpy
from rclpy.context import Context
from rclpy.signals import SignalHandlerOptions
from std_srvs.srv import Trigger

from nao_bringup.orchestrator import ReadinessTimeoutError, load_system

_NAO = Path(sys.executable).with_name("nao")  # the console script users run
UP = [str(_NAO), "up"] if _NAO.exists() else [sys.executable, "-m", "nao_bringup.cli.main", "up"]
GUARD = 60.0  # s; generous: DDS discovery and Python start-up on a loaded 2-core machine


# -- helpers ------------------------------------------------------------------------------

def process_table() -> dict[int, tuple[int, str]]:
    """pid -> (parent pid, state) of every process (Linux /proc)."""
    table = {}
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat", "rb") as stat:
                fields = stat.read().rsplit(b")", 1)[1].split()
        except OSError:
            continue
        table[int(name)] = (int(fields[1]), fields[0].decode())
    return table


def descendants(root: int) -> set[int]:
    children: dict[int, list[int]] = defaultdict(list)
    for pid, (parent, _) in process_table().items():
        children[parent].append(pid)
    found, todo = set(), [root]
    while todo:
        for child in children[todo.pop()]:
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def alive(pids: set[int]) -> set[int]:
    table = process_table()
    return {pid for pid in pids if pid in table and table[pid][1] not in ("Z", "X")}


def wait_until_gone(pids: set[int], timeout: float = 10.0) -> set[int]:
    deadline = time.monotonic() + timeout
    while alive(pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    return alive(pids)


class UpRun:
    """``nao up FILE`` in the background, its stdout collected line by line."""

    def __init__(self, system_file: Path, *extra: str) -> None:
        self.proc = subprocess.Popen([*UP, str(system_file), *extra], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        self.lines: list[str] = []
        self.seen: set[int] = set()  # every descendant pid observed
        self._cond = threading.Condition()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            with self._cond:
                self.lines.append(line.rstrip("\n"))
                self._cond.notify_all()

    def wait_for(self, pattern: str, after: int = 0, timeout: float = GUARD) -> tuple[int, str]:
        """Index and text of the first line at or after ``after`` matching ``pattern``."""
        regex = re.compile(pattern)
        deadline = time.monotonic() + timeout
        checked = after
        with self._cond:
            while True:
                for index in range(checked, len(self.lines)):
                    if regex.search(self.lines[index]):
                        return index, self.lines[index]
                checked = max(checked, len(self.lines))
                remaining = deadline - time.monotonic()
                if remaining <= 0 or (self.proc.poll() is not None and not self._reader.is_alive()):
                    output = "\n".join(self.lines[-40:])
                    pytest.fail(f"no line matching {pattern!r}; last output:\n{output}")
                self._cond.wait(min(remaining, 0.2))

    def record_descendants(self) -> set[int]:
        self.seen |= descendants(self.proc.pid)
        return self.seen

    def finish(self, timeout: float = GUARD) -> tuple[int, str, str]:
        """Wait for exit; return (exit code, all stdout, stderr)."""
        self.proc.wait(timeout=timeout)
        self._reader.join(5)
        assert self.proc.stderr is not None
        return self.proc.returncode, "\n".join(self.lines), self.proc.stderr.read()

    def cleanup(self) -> None:
        """Last resort after a failed test: kill what this run started, by pid."""
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        for pid in alive(self.seen):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def started_pid(line: str) -> int:
    match = re.search(r"process started with pid \[(\d+)\]", line)
    assert match, line
    return int(match.group(1))


def no_tracebacks(*texts: str, log_dir: Path | None = None) -> None:
    for text in texts:
        assert "Traceback" not in text, text
    if log_dir is not None:
        for log in log_dir.rglob("*.log"):
            assert "Traceback" not in log.read_text(errors="replace"), log


@pytest.fixture
def runs():
    started: list[UpRun] = []
    yield started
    for run in started:
        run.cleanup()


# -- nao up -------------------------------------------------------------------------------

LIFECYCLE = """
name: lifecycle
sigterm_timeout: 6   # generous: a loaded CI machine can be slow to stop rclpy
sigkill_timeout: 3
nodes:
  - name: talker
    module: nao_bringup.demo.talker_node
    parameters: [talker_params.yaml]
    respawn: true
    respawn_delay: 0.2
    ready: {topic: chatter}
    ready_timeout: 60
  - name: listener
    module: nao_bringup.demo.listener_node
    after: [talker]
    ready: {log: "I heard"}
    ready_timeout: 60
  - name: echo
    module: nao_bringup.demo.echo_service_node
    namespace: /demo
    ready: {service: echo}
    ready_timeout: 60
  - name: sleeper          # a shell whose background child ignores SIGINT: a grandchild
    cmd: [sh, -c, "echo sleeper up; sleep 300 & wait"]
    ros_args: false
"""


def test_up_starts_supervises_respawns_and_stops_cleanly(tmp_path, runs):
    (tmp_path / "talker_params.yaml").write_text(
        "/**:\n  ros__parameters:\n    rate: 10.0\n    message: orchestrated\n")
    (tmp_path / "system.yaml").write_text(LIFECYCLE)
    log_dir = tmp_path / "logs"
    run = UpRun(tmp_path / "system.yaml", "--log-dir", str(log_dir))
    runs.append(run)

    all_ready, _ = run.wait_for(r"^\[INFO\] \[up\]: all 4 nodes of 'lifecycle' are ready")
    out = run.lines[:all_ready]
    pids = {name: started_pid(next(line for line in out
                                   if line.startswith(f"[INFO] [{name}]: process started")))
            for name in ("talker", "listener", "echo", "sleeper")}
    text = "\n".join(out)
    assert re.search(r"^\[INFO\] \[talker\]: ready: topic /chatter after", text, re.M)
    assert re.search(r"^\[INFO\] \[echo\]: ready: service /demo/echo after", text, re.M)
    assert re.search(r"^\[INFO\] \[listener\]: ready: log /I heard/ after", text, re.M)
    # after: [talker] -- the listener starts only once the talker is ready.
    talker_ready = next(i for i, line in enumerate(out) if "[talker]: ready:" in line)
    listener_start = next(i for i, line in enumerate(out) if "[listener]: process started" in line)
    assert talker_ready < listener_start
    # Prefixed node output; the params file reached the talker.
    run.wait_for(r"^\[talker\] .*Publishing: 'orchestrated: \d+'")
    run.wait_for(r"^\[listener\] .*I heard: 'orchestrated: \d+'")
    run.wait_for(r"^\[sleeper\] sleeper up$")

    children = run.record_descendants()
    assert set(pids.values()) <= children
    grandchildren = children - set(pids.values())
    assert grandchildren, "the sleeper's background sleep should be a grandchild"

    # kill -9 the respawning talker: it comes back with a new pid and is heard again.
    os.kill(pids["talker"], signal.SIGKILL)
    died, _ = run.wait_for(rf"^\[ERROR\] \[talker\]: process has died \[pid {pids['talker']}, "
                           r"killed by SIGKILL")
    run.wait_for(r"^\[INFO\] \[talker\]: respawning in 0\.20 s", after=died)
    restarted, line = run.wait_for(r"^\[INFO\] \[talker\]: process started with pid", after=died)
    new_pid = started_pid(line)
    assert new_pid != pids["talker"]
    run.wait_for(r"^\[INFO\] \[talker\]: ready again \(restart 1\): topic /chatter", after=died)
    run.wait_for(r"^\[listener\] .*I heard: 'orchestrated: \d+'", after=restarted)
    assert alive({new_pid}) == {new_pid} and pids["talker"] not in alive({pids["talker"]})
    run.record_descendants()

    run.proc.send_signal(signal.SIGINT)
    code, stdout, stderr = run.finish()
    assert code == 0, stderr
    assert "[INFO] [up]: shutting down (SIGINT)" in stdout
    for name in ("talker", "listener", "echo"):
        assert re.search(rf"^\[INFO\] \[{name}\]: process has finished cleanly", stdout, re.M)
    # The sleeper's grandchild ignores SIGINT: only the group-wide SIGTERM stops it.
    assert "[WARN] [up]: sending SIGTERM to: sleeper" in stdout
    assert not wait_until_gone(run.seen), "orphan processes left behind"
    no_tracebacks(stdout, stderr, log_dir=log_dir)
    assert "Publishing: 'orchestrated:" in (log_dir / "talker.log").read_text()
    assert "I heard:" in (log_dir / "listener.log").read_text()
    assert "sleeper up" in (log_dir / "sleeper.log").read_text()
    assert "ready: service /demo/echo" in (log_dir / "nao_up.log").read_text()


def test_required_node_exit_brings_the_system_down(tmp_path, runs):
    (tmp_path / "system.yaml").write_text(f"""
nodes:
  - name: talker
    module: nao_bringup.demo.talker_node
    ready: {{topic: chatter}}
  - name: worker
    cmd: [{sys.executable}, -c, "import time; print('working'); time.sleep(2); exit(3)"]
    ros_args: false
    required: true
    after: [talker]   # the talker is up (past its imports) when the worker's exit stops it
""")
    run = UpRun(tmp_path / "system.yaml", "--log-dir", str(tmp_path / "logs"))
    runs.append(run)
    _, line = run.wait_for(r"^\[INFO\] \[talker\]: process started with pid")
    talker = started_pid(line)
    run.wait_for(r"^\[worker\] working$")
    run.record_descendants()
    code, stdout, stderr = run.finish()
    assert code == 1
    assert stderr.strip() == "nao up: error: required node 'worker' exited (exit code 3)"
    assert re.search(r"^\[INFO\] \[talker\]: process has finished cleanly", stdout, re.M)
    assert not wait_until_gone(run.seen | {talker})
    no_tracebacks(stdout, stderr, log_dir=tmp_path / "logs")


def test_sighup_stops_the_nodes_too(tmp_path, runs):
    """Closing the terminal (SIGHUP) must not orphan the nodes: they run in sessions of their
    own, so only the orchestrator gets the hang-up."""
    (tmp_path / "system.yaml").write_text("""
nodes:
  - name: sleeper
    cmd: [sh, -c, "echo sleeping; exec sleep 60"]
    ros_args: false
""")
    run = UpRun(tmp_path / "system.yaml", "--log-dir", str(tmp_path / "logs"))
    runs.append(run)
    _, line = run.wait_for(r"^\[INFO\] \[sleeper\]: process started with pid")
    sleeper = started_pid(line)
    run.wait_for(r"^\[sleeper\] sleeping$")
    run.record_descendants()
    run.proc.send_signal(signal.SIGHUP)
    code, stdout, stderr = run.finish()
    assert code == 0, stderr
    assert "[INFO] [up]: shutting down (SIGHUP)" in stdout, stdout
    assert not wait_until_gone(run.seen | {sleeper}), "orphan processes left behind"
    no_tracebacks(stdout, stderr, log_dir=tmp_path / "logs")


def test_readiness_timeout_is_a_clear_error_and_stops_everything(tmp_path, runs):
    (tmp_path / "system.yaml").write_text("""
nodes:
  - name: talker
    module: nao_bringup.demo.talker_node
    ready: {topic: /never_published}
    ready_timeout: 8
""")
    run = UpRun(tmp_path / "system.yaml", "--log-dir", str(tmp_path / "logs"))
    runs.append(run)
    _, line = run.wait_for(r"^\[INFO\] \[talker\]: process started with pid")
    talker = started_pid(line)
    run.wait_for(r"^\[talker\] .*Publishing:")  # it runs, but not what it declared
    run.record_descendants()
    code, stdout, stderr = run.finish()
    assert code == 1
    assert stderr.strip().splitlines() == [
        "nao up: error: node 'talker' not ready after 8 s (waiting for topic /never_published);"
        f" see {tmp_path / 'logs' / 'talker.log'}"]
    assert not wait_until_gone(run.seen | {talker})
    no_tracebacks(stdout, stderr, log_dir=tmp_path / "logs")


@pytest.mark.parametrize(("content", "expected"), [
    ("nodes: [{name: a, cmd: [x], respwan: true}]",
     "nodes[0] (a): unknown key 'respwan' (did you mean 'respawn'?)"),
    ("nodes:\n  - name: a\n    cmd: [x\n", "invalid YAML"),
    (None, "cannot read system file"),
])
def test_invalid_system_file_is_a_one_line_error(tmp_path, content, expected):
    path = tmp_path / "bad.yaml"
    if content is not None:
        path.write_text(content)
    result = subprocess.run([*UP, str(path)], capture_output=True, text=True, timeout=GUARD)
    assert result.returncode == 1
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("nao up: error: ") and expected in lines[0]


# -- Python API ---------------------------------------------------------------------------

def call_trigger(service: str, timeout: float = GUARD) -> Trigger.Response:
    context = Context()
    rclpy.init(args=[], context=context, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("orchestrator_test_client", context=context)
    try:
        client = node.create_client(Trigger, service)
        assert client.wait_for_service(timeout_sec=timeout), f"{service} not available"
        future = client.call_async(Trigger.Request())
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        executor.spin_until_future_complete(future, timeout_sec=timeout)
        assert future.done(), f"no answer from {service}"
        return future.result()
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def test_python_api_up_respawn_and_down(tmp_path):
    (tmp_path / "system.yaml").write_text("""
name: api
sigterm_timeout: 5
nodes:
  - name: talker
    module: nao_bringup.demo.talker_node
    respawn: true
    respawn_delay: 0.1
    ready: {topic: chatter}
    ready_timeout: 60
  - name: echo
    module: nao_bringup.demo.echo_service_node
    parameters: [{reply: pong}]
    ready: {service: echo}
    ready_timeout: 60
""")
    system = load_system(tmp_path / "system.yaml", log_dir=tmp_path / "logs", stream=None)
    with system:
        assert system.is_ready("talker") and system.is_ready("echo")
        first = system.pid("talker")
        assert first is not None and system.is_alive("talker")
        assert system.restart_count("talker") == 0
        assert call_trigger("/echo").message == "pong 1"  # inline parameters reached the node
        echo_pid = system.pid("echo")

        os.kill(first, signal.SIGKILL)
        deadline = time.monotonic() + GUARD
        while system.restart_count("talker") < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert system.restart_count("talker") == 1
        system.wait_ready("talker", timeout=GUARD)
        second = system.pid("talker")
        assert second is not None and second != first
    assert not system.is_alive("talker") and not system.is_alive("echo")
    assert system.exit_code == 0 and system.failure is None
    assert not wait_until_gone({first, second, echo_pid})
    no_tracebacks(log_dir=tmp_path / "logs")
    log = (tmp_path / "logs" / "nao_up.log").read_text()
    assert f"process has died [pid {first}, killed by SIGKILL" in log


def test_readiness_watches_the_domain_the_nodes_are_in(tmp_path):
    """``env: {ROS_DOMAIN_ID: null}`` puts the nodes in domain 0; the graph watcher looked in
    the orchestrator's own domain and the node never became ready."""
    (tmp_path / "system.yaml").write_text("""
name: domain_zero
env: {ROS_DOMAIN_ID: null}
nodes:
  - name: talker_domain_zero
    module: nao_bringup.demo.talker_node
    ready: {topic: chatter}
    ready_timeout: 30
""")
    if os.environ.get("ROS_DOMAIN_ID", "0") == "0":  # conftest draws 1-200 unless it is set
        pytest.skip("the tests themselves run in domain 0: nothing to tell apart")
    system = load_system(tmp_path / "system.yaml", log_dir=tmp_path / "logs", stream=None)
    with system:
        assert system.is_ready("talker_domain_zero")
    assert system.exit_code == 0 and system.failure is None


def test_a_second_request_before_the_stop_begins_still_escalates(tmp_path):
    """Two shutdown requests (Ctrl-C twice) in quick succession: the second skips the wait
    after SIGINT, also when both came before the stop began (it was lost then)."""
    (tmp_path / "system.yaml").write_text("""
sigterm_timeout: 20
nodes:
  - name: stubborn
    cmd: [sh, -c, "trap '' INT; echo ready; exec sleep 300"]
    ros_args: false
    ready: {log: "^ready$"}
""")
    system = load_system(tmp_path / "system.yaml", log_dir=tmp_path / "logs", stream=None)
    try:
        system.up()
        system.request_shutdown("first")
        system.request_shutdown("second")
        started = time.monotonic()
        system.run(handle_signals=False)
        assert time.monotonic() - started < 10.0  # not the 20 s SIGINT wait
        assert not system.is_alive("stubborn")
    finally:
        system.down()  # a failure above must not leave the `sleep 300` running


def test_python_api_readiness_timeout_raises_and_stops_children(tmp_path):
    (tmp_path / "system.yaml").write_text("""
nodes:
  - name: quiet
    cmd: [sh, -c, "echo starting; exec sleep 300"]
    ros_args: false
    ready: {log: "^never$"}
    ready_timeout: 1.5
""")
    system = load_system(tmp_path / "system.yaml", log_dir=tmp_path / "logs", stream=None)
    with pytest.raises(ReadinessTimeoutError, match=r"node 'quiet' not ready after 1\.5 s "
                                                r"\(waiting for log /\^never\$/\)"):
        system.up()
    assert system.exit_code == 1 and not system.is_alive("quiet")
    assert "starting" in system.log_file("quiet").read_text()


def test_dry_run_prints_command_lines_and_starts_nothing(tmp_path):
    result = subprocess.run([*UP, "demo", "--dry-run", "--log-dir", str(tmp_path / "logs")],
                            capture_output=True, text=True, timeout=GUARD)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].startswith("system 'demo' (3 nodes)")
    talker = next(line for line in lines if line.startswith("[talker] "))
    assert "-m nao_bringup.demo.talker_node --ros-args -r __node:=talker" in talker
    assert "--params-file" in talker and "-p use_sim_time:=false" in talker
    echo = next(line for line in lines if line.startswith("[echo_service] "))
    assert "-r __ns:=/demo" in echo and "-r echo:=ping" in echo
    assert not (tmp_path / "logs").exists()
    # it checks what a real start checks: a readiness name rclpy refuses
    (tmp_path / "bad_ready.yaml").write_text(
        "nodes: [{name: a, cmd: [sleep, '1'], ready: {topic: 'bad name'}}]\n")
    refused = subprocess.run([*UP, str(tmp_path / "bad_ready.yaml"), "--dry-run"],
                             capture_output=True, text=True, timeout=GUARD)
    assert refused.returncode == 1 and "is not a valid ROS name" in refused.stderr, refused
