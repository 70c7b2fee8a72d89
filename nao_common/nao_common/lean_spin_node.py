"""Spinning a lockstep node with little overhead per message (rclpy adapter, not a node).

rclpy's ``SingleThreadedExecutor`` gathers every entity of the node on each ``spin_once``
(publisher and subscription QoS event handlers, the parameter services, ...), builds a new rcl
wait set from them and wraps the callback in a task. In a ping-pong of a ``JointState`` and a
``JointCommand`` between two processes on the 2-core machine, the answering side spent
0.29-0.33 ms of CPU per round trip under ``rclpy.spin``, 0.17-0.19 ms under this loop and
0.15 ms with a bare wait set; a lockstep pair (the simulator and its controller) pays it on
both sides of every 10 ms tick.

:func:`spin_lean` waits on the node's subscriptions, timers, services and clients in one rcl
wait set (rebuilt only when the node's entities change) and calls the callbacks of ready
subscriptions directly (take, then call). Everything else that is ready (a timer, a service
request, a client response) is dispatched by a ``SingleThreadedExecutor`` with
``spin_once(0)``; QoS events (incompatible QoS warnings) are polled that way every
``poll_period`` s. Nodes with guard conditions or waitables other than QoS event handlers (an
action server, say) are spun by the plain executor instead. Single-threaded: callback groups
are not consulted.

Shutdown as with ``rclpy.spin``: when the context ends (rclpy's SIGINT/SIGTERM handlers end
it; a guard condition wakes the wait), ``ExternalShutdownException`` is raised.
:func:`until_shutdown` ends a ``main()`` quietly on every form of that end.
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager

import rclpy
from rclpy.event_handler import EventHandler
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerGuardCondition
from rclpy.subscription import Subscription

POLL_PERIOD = 1.0  # s of wall time between two polls of everything else (QoS events)


def _entities(node: Node) -> tuple[tuple, tuple, tuple, tuple]:
    return (tuple(node.subscriptions), tuple(node.timers), tuple(node.services),
            tuple(node.clients))


def spin_lean(node: Node, poll_period: float = POLL_PERIOD) -> None:
    """Spin ``node`` until its context shuts down (see the module docstring)."""
    context = node.context
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        if list(node.guards) or any(not isinstance(w, EventHandler) for w in node.waitables):
            executor.spin()
            return
        sigint = SignalHandlerGuardCondition(context=context)
        try:
            _spin(node, executor, sigint, poll_period)
        finally:
            sigint.destroy()
    finally:
        executor.shutdown(timeout_sec=0)


def _spin(node: Node, executor: SingleThreadedExecutor, sigint: SignalHandlerGuardCondition,
          poll_period: float) -> None:
    context = node.context
    entities = None
    next_poll = time.monotonic() + poll_period
    # The handles of the waited-on entities are held while they are in the wait set (a
    # destroy meanwhile is deferred by rclpy until they are released, at the next rebuild).
    handles = ExitStack()
    try:
        while context.ok():
            if _entities(node) != entities:
                handles.close()
                entities = _entities(node)
                subscriptions, timers, services, clients = entities
                for entity in (*subscriptions, *timers, *services, *clients, sigint):
                    handles.enter_context(entity.handle)
                # the context too, as rclpy's executor does: without it 3 of 46 SIGINTs of
                # the state publisher ended in a segfault in destroy_node (0 of 40 with it)
                handles.enter_context(context.handle)
                wait_set = _rclpy.WaitSet(len(subscriptions), 1, len(timers), len(clients),
                                          len(services), 0, context.handle)
            wait_set.clear_entities()
            for subscription in subscriptions:
                wait_set.add_subscription(subscription.handle)
            for timer in timers:
                wait_set.add_timer(timer.handle)
            for service in services:
                wait_set.add_service(service.handle)
            for client in clients:
                wait_set.add_client(client.handle)
            wait_set.add_guard_condition(sigint.handle)
            wait_set.wait(max(0, round((next_poll - time.monotonic()) * 1e9)))
            if not context.ok():
                raise ExternalShutdownException()
            ready = wait_set.get_ready_entities("subscription")
            for subscription in subscriptions:
                if subscription.handle.pointer in ready:
                    _take_and_call(subscription)
            now = time.monotonic()
            if now >= next_poll or (wait_set.get_ready_entities("timer")
                                    or wait_set.get_ready_entities("service")
                                    or wait_set.get_ready_entities("client")):
                executor.spin_once(timeout_sec=0)
                if now >= next_poll:
                    next_poll = now + poll_period
    finally:
        handles.close()


def _take_and_call(subscription: Subscription) -> None:
    message_and_info = subscription.handle.take_message(subscription.msg_type, subscription.raw)
    if message_and_info is None:  # the message went away meanwhile (e.g. a lost match)
        return
    if subscription._callback_type is Subscription.CallbackType.MessageOnly:
        subscription.callback(message_and_info[0])
    else:
        subscription.callback(*message_and_info)


def spin_waking(node: Node, period: float = 0.5) -> None:
    """``rclpy.spin`` that wakes at least every ``period`` [s] until the context shuts down.

    A node with nothing to wait on (only a latched publisher, or no map yet) sleeps in
    ``rclpy.spin`` through SIGTERM: rclpy's handler shuts the context down but does not wake
    the wait set. Waking every ``period`` ends it within that.
    """
    while rclpy.ok(context=node.context):
        rclpy.spin_once(node, timeout_sec=period)


def start_node(factory: Callable[[], Node], name: str) -> Node | None:
    """``factory()``, or None after one line on stderr when the node can not start from its
    parameters (a ValueError of their checks, rclpy's ParameterException for a wrong type): a
    user's bad value is not a traceback. The caller then exits with 1."""
    try:
        return factory()
    except (ValueError, ParameterException) as error:
        print(f"{name}: error: cannot start: {error}", file=sys.stderr, flush=True)
        return None


@contextmanager
def until_shutdown(grace: float = 1.0) -> Iterator[None]:
    """``with until_shutdown(): rclpy.spin(node)``: leaves the block quietly on shutdown.

    rclpy's signal handlers shut the default context down; a spinning executor then raises
    ``ExternalShutdownException`` (or ``KeyboardInterrupt`` reaches Python first). When the signal
    lands between the executor's ``context.ok()`` check and the creation of its next wait set,
    rclpy raises ``RCLError: failed to initialize wait set: the given context is not valid``
    instead (seen once in a fresh clone's test run: the talker demo's log held that traceback).
    When the signal's ``KeyboardInterrupt`` is raised inside the Python code that builds a taken
    message (the message class's constructor, called from rclpy's C++ ``take_message``), the
    conversion returns nothing and pybind11 turns it into ``RuntimeError: Unable to convert call
    argument '0' to Python object`` (a fresh clone's mission: the walking node exited with 1 on
    shutdown). :func:`until_shutdown` treats all of them as the end of the node. The signal's
    two effects race: rclpy's signal thread shuts the context down, Python raises the
    ``KeyboardInterrupt`` in the main thread, either may come first (a fresh clone's planner
    node saw the conversion error while the context was still valid). So a ``RuntimeError``
    (``RCLError`` is one) is re-raised only if the context stays valid for ``grace`` [s] more
    (a real error; it reaches the caller that much later), and after a ``KeyboardInterrupt``
    the block ends once the context is down (at most ``grace`` later), so that the caller
    destroys its node after the middleware's shutdown, not during it.
    """
    try:
        yield
    except ExternalShutdownException:
        pass
    except KeyboardInterrupt:
        # rclpy's signal thread may still be shutting the context down (rmw_shutdown): the
        # caller's clean-up destroying publishers meanwhile crashed Fast DDS (a segfault in
        # Publisher.destroy, in 2 to 4 of 12 runs of the state publisher's node test)
        _shuts_down_within(grace)
    except RuntimeError:  # RCLError, or the interrupted message conversion
        if not _shuts_down_within(grace):
            raise
    # After a shutdown, SIGINT does nothing for the rest of the process (main thread only).
    # The main thread can see the shutdown (the executor's ExternalShutdownException, or a
    # loop on rclpy.ok() ending) before Python raises the signal's KeyboardInterrupt (the
    # signal may land in a DDS thread), which then hit the caller's clean-up after the
    # block (a fresh clone's `nao topic echo` exited with 130 on one SIGINT). A pending
    # signal runs the handler installed by then: a no-op (not SIG_IGN, which children would
    # inherit across exec). After a SIGTERM shutdown later SIGINTs do nothing too: the
    # process is ending either way.
    while True:
        try:
            if not rclpy.ok() and threading.current_thread() is threading.main_thread():
                signal.signal(signal.SIGINT, _after_shutdown)
            return
        except KeyboardInterrupt:  # the late interrupt itself, before the no-op took over
            continue


def _shuts_down_within(grace: float) -> bool:
    """Whether the default context is shut down now or within ``grace`` [s] (polled).

    ``rclpy.ok()`` turns false only after ``rcl_shutdown`` has shut the middleware down (rcl
    invalidates the context after ``rmw_shutdown`` returns). A second SIGINT meanwhile does
    not end the wait early.
    """
    deadline = time.monotonic() + grace
    while True:
        try:
            if not rclpy.ok():
                return True
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.01)
        except KeyboardInterrupt:
            continue


def _after_shutdown(signum: int, frame: object) -> None:
    """SIGINT handler once :func:`until_shutdown` has seen the shutdown: nothing to do."""
