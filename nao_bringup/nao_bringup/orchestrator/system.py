"""A running system: start the nodes of a system file, await their readiness, supervise them
(respawn with back-off, bring everything down when a required node dies) and stop them
(SIGINT, then SIGTERM, then SIGKILL, to each process group).

Start order: nodes start in file order without waiting for each other, except that a node
with ``after: [a, b]`` starts only once ``a`` and ``b`` are ready. :meth:`System.up` returns
when every node is ready.
"""

from __future__ import annotations

import os
import re
import signal
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType, TracebackType
from typing import Any, TextIO

from nao_bringup.orchestrator.command import CommandError, build_argv, build_env, describe_argv
from nao_bringup.orchestrator.console import Console
from nao_bringup.orchestrator.process import ManagedProcess
from nao_bringup.orchestrator.respawn import Backoff
from nao_bringup.system_file import NodeSpec, SystemSpec, load_system_file, resolve_ros_name

POLL_PERIOD = 0.05  # s between two looks at the children (exits, readiness, respawns)
FINAL_KILL_WAIT = 5.0  # s to wait for the kernel to reap after SIGKILL


class OrchestratorError(RuntimeError):
    """The system could not be brought up or failed; the message is one line."""


class ReadinessTimeoutError(OrchestratorError):
    """A node did not become ready within its ``ready_timeout``."""


class NodeExitedError(OrchestratorError):
    """A node exited before it became ready (and will not be respawned)."""


class SystemFailedError(OrchestratorError):
    """The system went down (a required node died, or a shutdown was requested)."""


class StartupInterruptedError(SystemFailedError):
    """A shutdown was requested (signal, :meth:`System.request_shutdown`) during startup."""


@dataclass
class _Node:
    """Runtime state of one node of the system."""

    spec: NodeSpec
    argv: list[str]
    env: dict[str, str]
    log_path: Path
    backoff: Backoff
    ready_name: str | None = None  # resolved topic/service name for graph readiness
    pattern: re.Pattern[str] | None = None  # for log readiness
    process: ManagedProcess | None = None
    restarts: int = 0
    first_start: float | None = None  # time.monotonic()
    baseline: frozenset[bytes] = frozenset()
    ready: threading.Event = field(default_factory=threading.Event)
    respawn_at: float | None = None
    finished: bool = False  # exited for good (no respawn coming)


class System:
    """The processes of a :class:`~nao_bringup.system_file.SystemSpec`.

    Use as a context manager (``with load_system(path) as system: ...``), or call
    :meth:`up` and :meth:`down`, or :meth:`run` to run until SIGINT/SIGTERM.

    Args:
        spec: the validated system file.
        log_dir: where ``<node>.log`` files go (overrides the file's ``log_dir``; default:
            ``$ROS_LOG_DIR`` or ``~/.ros/log``, then ``nao_up/<name>_<time>_<pid>``).
        stream: console for prefixed node output and messages (``True``: ``sys.stdout``,
            ``None``: silent; the orchestrator's messages still go to ``nao_up.log``).
        echo_nodes: echo node output to ``stream`` (it always goes to the log files).
        sigterm_timeout, sigkill_timeout: shutdown escalation delays (s), overriding the file.
    """

    def __init__(self, spec: SystemSpec, *, log_dir: str | os.PathLike[str] | None = None,
                 stream: TextIO | None | bool = True, echo_nodes: bool = True,
                 sigterm_timeout: float | None = None,
                 sigkill_timeout: float | None = None) -> None:
        self.spec = spec
        self.log_dir = Path(log_dir) if log_dir is not None else default_log_dir(spec)
        self.sigterm_timeout = (spec.sigterm_timeout if sigterm_timeout is None
                                else sigterm_timeout)
        self.sigkill_timeout = (spec.sigkill_timeout if sigkill_timeout is None
                                else sigkill_timeout)
        self.console = Console(stream, echo_nodes)
        self._nodes: dict[str, _Node] = {}
        self._watcher: Any = None  # readiness.GraphWatcher, imported only when needed
        self._lock = threading.RLock()  # node state
        self._shutdown_lock = threading.Lock()
        self._supervisor: threading.Thread | None = None
        self._started = False
        self._stopping = False
        self._down = threading.Event()  # everything stopped
        self._escalate = threading.Event()  # skip to the next shutdown signal now
        self._shutdown_requested: str | None = None
        self._failure: str | None = None

    # -- public API -----------------------------------------------------------------------

    @property
    def names(self) -> list[str]:
        return [node.name for node in self.spec.nodes]

    @property
    def failure(self) -> str | None:
        """Why the system failed (required node died, readiness timeout), or ``None``."""
        return self._failure

    @property
    def exit_code(self) -> int:
        """0 unless the system failed."""
        return 0 if self._failure is None else 1

    def is_alive(self, name: str) -> bool:
        process = self._node(name).process
        return process is not None and process.running()

    def pid(self, name: str) -> int | None:
        """Pid of the node's current process (``None`` if not running)."""
        process = self._node(name).process
        return process.pid if process is not None and process.running() else None

    def restart_count(self, name: str) -> int:
        """How many times the node was respawned."""
        return self._node(name).restarts

    def log_file(self, name: str) -> Path:
        """The node's ``<log_dir>/<name>.log`` (stdout and stderr of all its runs)."""
        return self._node(name).log_path

    def is_ready(self, name: str) -> bool:
        return self._node(name).ready.is_set()

    def up(self) -> None:
        """Start every node and wait until all are ready.

        On failure everything already started is stopped before the exception propagates.

        Raises:
            ReadinessTimeoutError, NodeExitedError, SystemFailedError, OrchestratorError:
                see their docs.
        """
        if self._started:
            raise OrchestratorError("system already started")
        self._started = True
        try:
            self._prepare()
            self._supervisor = threading.Thread(target=self._supervise, name="nao-up-supervisor",
                                                daemon=True)
            self._supervisor.start()
            for spec in self.spec.nodes:
                for dependency in spec.after:
                    self.wait_ready(dependency)
                self._check_running()
                self._spawn(self._nodes[spec.name])
            self.wait_ready()
        except BaseException as error:
            failed = (isinstance(error, OrchestratorError)
                      and not isinstance(error, StartupInterruptedError))
            if failed and self._failure is None:
                self._failure = str(error)
            self._shutdown(self._failure or self._shutdown_requested or "startup interrupted")
            raise
        self.console.info("up", f"all {len(self._nodes)} nodes of '{self.spec.name}' are ready")

    def wait_ready(self, name: str | None = None, timeout: float | None = None) -> None:
        """Block until node ``name`` (default: every node) is ready.

        ``timeout`` (s) overrides the nodes' ``ready_timeout``, which counts from a node's
        first start.

        Raises:
            ReadinessTimeoutError: not ready in time. NodeExitedError: died first, no respawn.
            SystemFailedError: the system went down meanwhile.
        """
        names = [name] if name is not None else self.names
        start = time.monotonic()
        for each in names:
            node = self._node(each)
            while not node.ready.wait(POLL_PERIOD):
                self._check_running()
                what = self._describe_ready(node)
                if node.finished:
                    code = node.process.returncode if node.process else None
                    raise NodeExitedError(f"node '{each}' exited (exit code {code}) before it "
                                          f"was ready (waiting for {what}); see {node.log_path}")
                limit = timeout if timeout is not None else node.spec.ready_timeout
                since = start if timeout is not None else node.first_start
                if since is not None and time.monotonic() - since > limit:
                    raise ReadinessTimeoutError(f"node '{each}' not ready after {limit:g} s "
                                                f"(waiting for {what}); see {node.log_path}")

    def down(self) -> int:
        """Stop every node (SIGINT, SIGTERM, SIGKILL escalation); return :attr:`exit_code`."""
        self._shutdown("shutdown requested")
        return self.exit_code

    def request_shutdown(self, reason: str = "shutdown requested") -> None:
        """Ask :meth:`run` to stop the system (safe from signal handlers and other threads);
        a second request escalates an ongoing shutdown to the next signal."""
        if self._shutdown_requested is not None or self._stopping:
            self._escalate.set()
        if self._shutdown_requested is None:
            self._shutdown_requested = reason

    def run(self, handle_signals: bool = True) -> int:
        """Bring the system up (if not yet), run it until SIGINT/SIGTERM, :meth:`request_shutdown`
        or a required node's death, then stop it. Returns :attr:`exit_code`.

        With ``handle_signals`` (main thread only) SIGINT, SIGTERM and SIGHUP (the terminal
        closed: the nodes run in sessions of their own, so the hang-up would not reach them)
        request the shutdown; a second signal escalates it (skips the wait for the current
        signal).
        """
        previous: dict[int, Any] = {}
        if handle_signals:
            def on_signal(signum: int, _frame: FrameType | None) -> None:
                self.request_shutdown(signal.Signals(signum).name)

            for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
                previous[signum] = signal.signal(signum, on_signal)
        try:
            if not self._started:
                try:
                    self.up()
                except StartupInterruptedError:
                    pass  # already stopped; a requested stop is not a failure
            while self._shutdown_requested is None and not self._down.is_set():
                self._down.wait(0.1)
            self._shutdown(self._shutdown_requested or self._failure or "stopped")
        finally:
            for signum, handler in previous.items():
                signal.signal(signum, handler)
        return self.exit_code

    def __enter__(self) -> System:
        self.up()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.down()

    # -- internals ------------------------------------------------------------------------

    def _node(self, name: str) -> _Node:
        try:
            return self._nodes[name]
        except KeyError:
            if name in self.names:
                raise OrchestratorError("system not started") from None
            raise KeyError(f"no node '{name}' in system '{self.spec.name}'") from None

    def _check_running(self) -> None:
        if self._failure is not None:
            raise SystemFailedError(self._failure)
        if self._shutdown_requested is not None:
            raise StartupInterruptedError(f"startup interrupted ({self._shutdown_requested})")
        if self._stopping:
            raise SystemFailedError("system is shutting down")

    def _prepare(self) -> None:
        try:
            self.log_dir.mkdir(parents=True, exist_ok=True)
            self.console.open_log(self.log_dir / "nao_up.log")
        except OSError as error:
            raise OrchestratorError(f"cannot write log directory {self.log_dir}: "
                                    f"{error.strerror}") from None
        self.console.info("up", f"system '{self.spec.name}': log files in {self.log_dir}")
        needs_graph = False
        for spec in self.spec.nodes:
            try:
                argv = build_argv(spec, self.spec, self.log_dir / "params")
            except CommandError as error:
                raise OrchestratorError(f"node '{spec.name}': {error}") from None
            node = _Node(spec=spec, argv=argv,
                         env=build_env(self.spec, self.log_dir, spec),
                         log_path=self.log_dir / f"{spec.name}.log",
                         backoff=Backoff(spec.respawn_delay, spec.respawn_max_delay))
            if spec.ready is not None and spec.ready.kind in ("topic", "service"):
                node.ready_name = ready_name(spec)
                needs_graph = True
            elif spec.ready is not None:
                node.pattern = re.compile(spec.ready.value)
            self._nodes[spec.name] = node
        if needs_graph:
            from nao_bringup.orchestrator.readiness import GraphWatcher

            try:
                self._watcher = GraphWatcher(build_env(self.spec, self.log_dir))
            except Exception as error:  # rclpy raises its own types (RCLError, ...)
                raise OrchestratorError(f"cannot create the graph watcher node: {error}") from None

    @staticmethod
    def _describe_ready(node: _Node) -> str:
        if node.spec.ready is None:
            return "start"
        if node.ready_name is not None:
            return f"{node.spec.ready.kind} {node.ready_name}"
        return node.spec.ready.describe()

    def _endpoints(self, node: _Node) -> frozenset[bytes]:
        assert node.spec.ready is not None and node.ready_name is not None
        spec = node.spec
        owner = (spec.name, spec.namespace or "/") if spec.ros_args else None
        return self._watcher.endpoints(spec.ready.kind, node.ready_name, owner)

    def _spawn(self, node: _Node) -> None:
        with self._lock:
            if self._stopping:
                return
            if node.ready_name is not None:
                node.baseline = self._endpoints(node)
            process = ManagedProcess(node.spec.name, node.argv, node.env, node.log_path,
                                     self.console)
            if node.pattern is not None:
                process.on_line = lambda line, p=process: self._on_line(node, p, line)
            node.ready.clear()
            node.respawn_at = None
            try:
                pid = process.start()
            except OSError as error:
                raise OrchestratorError(
                    f"node '{node.spec.name}': cannot run '{describe_argv(node.argv[:1])}': "
                    f"{error.strerror}") from None
            node.process = process
            if node.first_start is None:
                node.first_start = process.started_at
            self.console.info(node.spec.name, f"process started with pid [{pid}]")
            if node.spec.ready is None:
                node.ready.set()

    def _on_line(self, node: _Node, process: ManagedProcess, line: str) -> None:
        assert node.pattern is not None
        if not node.ready.is_set() and node.pattern.search(line):
            with self._lock:
                if node.process is process and not node.ready.is_set():
                    self._mark_ready(node)

    def _mark_ready(self, node: _Node) -> None:
        assert node.process is not None and node.spec.ready is not None
        elapsed = time.monotonic() - node.process.started_at
        again = f" again (restart {node.restarts})" if node.restarts else ""
        self.console.info(node.spec.name, f"ready{again}: {self._describe_ready(node)} "
                          f"after {elapsed:.2f} s")
        node.ready.set()

    def _supervise(self) -> None:
        """Supervisor thread: exits, graph readiness, respawns, required deaths."""
        while not self._down.wait(POLL_PERIOD):
            fatal: str | None = None
            with self._lock:
                if self._stopping:
                    return
                now = time.monotonic()
                for node in self._nodes.values():
                    fatal = self._supervise_node(node, now) or fatal
            if fatal is not None:
                self._failure = fatal
                self._shutdown(fatal)
                return

    def _supervise_node(self, node: _Node, now: float) -> str | None:
        """Look at one node; return a failure message if the system must go down."""
        process = node.process
        if node.respawn_at is not None and now >= node.respawn_at:
            node.restarts += 1
            try:
                self._spawn(node)
            except OrchestratorError as error:
                self.console.error(node.spec.name, str(error))
                node.respawn_at = now + node.backoff.next_delay(0.0)
            return None
        if process is None or process.exit_reported:
            return None
        code = process.poll()
        if code is None:
            if node.ready_name is not None and not node.ready.is_set():
                if self._endpoints(node) - node.baseline:
                    self._mark_ready(node)
            return None
        self._report_exit(node, process, code)
        process.kill_leftovers()
        if node.spec.required:
            return f"required node '{node.spec.name}' exited (exit code {code})"
        if node.spec.respawn:
            delay = node.backoff.next_delay(now - process.started_at)
            node.respawn_at = now + delay
            self.console.info(node.spec.name, f"respawning in {delay:.2f} s")
        else:
            node.finished = True
        return None

    def _report_exit(self, node: _Node, process: ManagedProcess, code: int) -> None:
        process.exit_reported = True
        if code == 0:
            self.console.info(node.spec.name, f"process has finished cleanly [pid {process.pid}]")
        else:
            cause = (f"killed by {signal.Signals(-code).name}" if code < 0 and
                     -code in signal.valid_signals() else f"exit code {code}")
            report = self.console.info if self._stopping else self.console.error
            report(node.spec.name, f"process has died [pid {process.pid}, {cause}, "
                   f"cmd: {describe_argv(process.argv)}]")

    def _shutdown(self, reason: str) -> None:
        """Stop everything once; later callers wait until it is done."""
        with self._shutdown_lock:
            if self._down.is_set():
                return
            with self._lock:
                self._stopping = True
            if self._nodes:
                self.console.info("up", f"shutting down ({reason})")
            self._stop_processes()
            self._down.set()
            supervisor = self._supervisor
            if supervisor is not None and supervisor is not threading.current_thread():
                supervisor.join(2.0)
            for node in self._nodes.values():
                if node.process is not None:
                    node.process.join_output(2.0)
            if self._watcher is not None:
                self._watcher.close()
                self._watcher = None
            self.console.close()

    def _stop_processes(self) -> None:
        """SIGINT every process group, then SIGTERM, then SIGKILL, each after its timeout."""
        processes = [(node, node.process) for node in self._nodes.values()
                     if node.process is not None]
        phases = ((signal.SIGINT, self.sigterm_timeout), (signal.SIGTERM, self.sigkill_timeout),
                  (signal.SIGKILL, FINAL_KILL_WAIT))
        # (not cleared here: a second request that came before this point still escalates)
        for signum, timeout in phases:
            alive = [(node, p) for node, p in processes if p.group_alive()]
            if not alive:
                break
            if signum != signal.SIGINT:
                names = ", ".join(node.spec.name for node, _ in alive)
                self.console.warn("up", f"sending {signum.name} to: {names}")
            for _, process in alive:
                process.signal_group(signum)
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline and not self._escalate.is_set():
                self._reap(processes)
                if not any(p.group_alive() for _, p in alive):
                    break
                time.sleep(POLL_PERIOD)
            self._escalate.clear()
        self._reap(processes)
        for node, process in processes:
            if process.group_alive():
                self.console.error(node.spec.name, f"process group {process.pid} survived "
                                   "SIGKILL")

    def _reap(self, processes: list[tuple[_Node, ManagedProcess]]) -> None:
        for node, process in processes:
            code = process.poll()
            if code is not None and not process.exit_reported:
                self._report_exit(node, process, code)


def default_log_dir(spec: SystemSpec) -> Path:
    """The file's ``log_dir``, else a fresh ``<ROS log dir>/nao_up/<name>_<time>_<pid>``."""
    if spec.log_dir is not None:
        return spec.log_dir
    root = os.environ.get("ROS_LOG_DIR") or os.path.join(
        os.environ.get("ROS_HOME", os.path.expanduser("~/.ros")), "log")
    stamp = time.strftime("%Y-%m-%d-%H-%M-%S")
    return Path(root) / "nao_up" / f"{spec.name}_{stamp}_{os.getpid()}"


def load_system(path: str | os.PathLike[str], **options: Any) -> System:
    """Read and validate a system file and return its (not yet started) :class:`System`.

    ``options`` are :class:`System`'s keyword arguments. Raises
    :class:`~nao_bringup.system_file.SystemFileError` for an invalid file.
    """
    return System(load_system_file(path), **options)


def ready_name(node: NodeSpec) -> str:
    """The full name of a node's readiness topic or service, checked: an OrchestratorError
    before any node starts unless rclpy accepts it (rclpy's own exception came out of ``nao
    up`` as a traceback, later). ``nao up --dry-run`` checks it too."""
    from rclpy.validate_full_topic_name import validate_full_topic_name

    kind = node.ready.kind
    name = resolve_ros_name(node.ready.value, node.namespace, node.name)
    try:
        validate_full_topic_name(name, is_service=kind == "service")
        return name
    except Exception as error:  # noqa: BLE001 - rclpy's InvalidTopicNameException and kin
        # its first line ends with ':' (the name and a caret follow)
        reason = str(error).splitlines()[0].rstrip(": ")
        raise OrchestratorError(f"node '{node.name}': ready {kind} '{name}' is not a valid ROS "
                                f"name: {reason}") from None
