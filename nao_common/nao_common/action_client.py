"""An rclpy ``ActionClient`` that may send requests from one thread while another spins it.

rclpy's ``ActionClient.send_goal_async`` (likewise ``_get_result_async`` and
``_cancel_goal_async``) sends the request first and records its sequence number afterwards.
When an executor spins the client in another thread, the response can be taken and executed
in between; ``execute`` then finds no pending request, logs "Ignoring unexpected goal
response. There may be more than one action server" and the caller's future never completes.
This is ros2/rclpy#1123; the fix upstream (rclpy#1308, backported to Jazzy in #1519) holds
one lock around sending-and-recording and around handling a response. The rclpy installed
here (ros-jazzy-rclpy 7.1.6, the package `rclpy` 7.1.5) predates it, and the mission runner
sends its goals from its main thread while its monitor node spins in a background thread; one
mission in a fresh-clone test run hung to its timeout this way.

:class:`ActionClient` adds that lock. Only the goal, cancel and result responses are
handled under it: those run no user code that awaits. Feedback and status are handled
outside it, so a feedback callback may itself send or cancel (the lock is reentrant, too).
"""

from __future__ import annotations

import threading

from rclpy.action import ActionClient as _RclpyActionClient

RESPONSE_KEYS = ("goal", "cancel", "result")


class ActionClient(_RclpyActionClient):
    """``rclpy.action.ActionClient`` with the thread-safety fix of rclpy#1308 (same API)."""

    def __init__(self, *args, **kwargs) -> None:
        self._request_lock = threading.RLock()
        super().__init__(*args, **kwargs)

    def send_goal_async(self, *args, **kwargs):
        with self._request_lock:
            return super().send_goal_async(*args, **kwargs)

    def _get_result_async(self, goal_handle):
        with self._request_lock:
            return super()._get_result_async(goal_handle)

    def _cancel_goal_async(self, goal_handle):
        with self._request_lock:
            return super()._cancel_goal_async(goal_handle)

    async def execute(self, taken_data) -> None:
        responses = {key: taken_data[key] for key in RESPONSE_KEYS if key in taken_data}
        others = {key: value for key, value in taken_data.items() if key not in responses}
        if responses:
            with self._request_lock:
                # no await is reached for these keys: the coroutine runs to its end here
                await super().execute(responses)
        if others:
            await super().execute(others)
