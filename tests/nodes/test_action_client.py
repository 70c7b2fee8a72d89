"""``nao_common.action_client.ActionClient`` over real DDS: a goal sent from the main thread
while an executor spins the client in another thread gets its answer, even when the
response arrives before ``send_goal_async`` has recorded the request (ros2/rclpy#1123).

The window between sending a request and recording it is microseconds wide, so the test
makes the race happen every time: the client's rcl handle is wrapped so that sending a goal,
result or cancel request returns only after the executor thread has taken the response, and
0.3 s later. rclpy's own ``ActionClient`` drops the answer in this situation (asserted too,
so that the test shows the hazard is real with the installed rclpy); the locked one does
not."""

from __future__ import annotations

import threading
import time

import pytest
import rclpy
from rclpy.action import ActionClient as RclpyActionClient
from rclpy.action import ActionServer
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from nao_common.action_client import ActionClient
from nao_msgs.action import ExecuteFootsteps

ACTION = "/race_execute"
DELAY = 0.3  # s by which a sent request is recorded late


class LateRecording:
    """Forwards to an rclpy action client handle; sending a goal, result or cancel request
    returns only after the executor thread has taken its response, and ``DELAY`` s more (in
    which it runs ``execute`` on it, unless a lock holds it back)."""

    KINDS = ("goal", "result", "cancel")

    def __init__(self, handle) -> None:
        self._handle = handle
        self.taken = {kind: threading.Event() for kind in self.KINDS}

    def __getattr__(self, name):
        return getattr(self._handle, name)

    def __enter__(self):
        return self._handle.__enter__()

    def __exit__(self, *exc):
        return self._handle.__exit__(*exc)

    def _send(self, kind: str, request) -> int:
        self.taken[kind].clear()
        sequence = getattr(self._handle, f"send_{kind}_request")(request)
        self.taken[kind].wait(timeout=10.0)
        time.sleep(DELAY)
        return sequence

    def _take(self, kind: str, response_type):
        taken = getattr(self._handle, f"take_{kind}_response")(response_type)
        if taken[0] is not None:  # (None, None) when there was nothing to take
            self.taken[kind].set()
        return taken

    def send_goal_request(self, request):
        return self._send("goal", request)

    def send_result_request(self, request):
        return self._send("result", request)

    def send_cancel_request(self, request):
        return self._send("cancel", request)

    def take_goal_response(self, response_type):
        return self._take("goal", response_type)

    def take_result_response(self, response_type):
        return self._take("result", response_type)

    def take_cancel_response(self, response_type):
        return self._take("cancel", response_type)


def _execute(goal_handle):
    goal_handle.succeed()
    result = ExecuteFootsteps.Result()
    result.success, result.steps_done = True, len(goal_handle.request.plan.steps)
    return result


@pytest.fixture
def spun():
    """A server node and a client node in one context, each spun by its own background
    thread; yields the client node."""
    context = rclpy.context.Context()
    rclpy.init(context=context)
    server_node = Node("race_server", context=context)
    client_node = Node("race_client", context=context)
    server = ActionServer(server_node, ExecuteFootsteps, ACTION, _execute)
    executors, threads = [], []
    for node in (server_node, client_node):
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        executors.append(executor)
        threads.append(threading.Thread(target=executor.spin, daemon=True))
        threads[-1].start()
    yield client_node
    for executor in executors:
        executor.shutdown()
    for thread in threads:
        thread.join(timeout=5.0)
    server.destroy()
    server_node.destroy_node()
    client_node.destroy_node()
    rclpy.shutdown(context=context)


def _wait(future, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not future.done():
        time.sleep(0.01)
    return future.done()


def _late_client(node: Node, cls):
    client = cls(node, ExecuteFootsteps, ACTION)
    assert client.wait_for_server(timeout_sec=10.0)
    client._client_handle = LateRecording(client._client_handle)
    return client


def test_rclpy_action_client_drops_an_early_goal_response(spun):
    client = _late_client(spun, RclpyActionClient)
    try:
        sent = client.send_goal_async(ExecuteFootsteps.Goal())
        assert not _wait(sent, 2.0), \
            "rclpy's ActionClient no longer loses this response: is rclpy#1308 installed?"
    finally:
        client.destroy()


def test_locked_action_client_gets_early_goal_and_result_responses(spun):
    client = _late_client(spun, ActionClient)
    try:
        for _ in range(3):  # and again on the same client
            sent = client.send_goal_async(ExecuteFootsteps.Goal())
            assert _wait(sent, 5.0), "goal response lost"
            handle = sent.result()
            assert handle.accepted
            done = handle.get_result_async()
            assert _wait(done, 5.0), "result response lost"
            assert done.result().result.success
    finally:
        client.destroy()


def test_locked_action_client_gets_an_early_cancel_response(spun):
    client = _late_client(spun, ActionClient)
    try:
        sent = client.send_goal_async(ExecuteFootsteps.Goal())
        assert _wait(sent, 5.0)
        cancel = sent.result().cancel_goal_async()  # the goal has finished: an answer all the same
        assert _wait(cancel, 5.0), "cancel response lost"
    finally:
        client.destroy()
