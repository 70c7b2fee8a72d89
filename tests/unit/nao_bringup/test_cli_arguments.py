"""The ``nao`` CLI's argument checks: bad numbers end with argparse's usage error (exit 2)
naming the option, never with a traceback later."""

from __future__ import annotations

import os

import pytest

from nao_bringup.cli.main import build_parser


@pytest.mark.parametrize("argv", [
    ["bag", "play", "b", "--start-offset", "inf"],
    ["bag", "play", "b", "--start-offset", "nan"],
    ["bag", "play", "b", "--start-offset", "-1"],
    ["bag", "play", "b", "--clock", "inf"],
    ["bag", "play", "b", "--clock", "0"],
    # NaN waits never ended (a NaN deadline never passes)
    ["topic", "echo", "/x", "--timeout", "nan"],
    ["topic", "pub", "/x", "std_msgs/msg/String", "--once", "--keep-alive", "nan"],
    ["topic", "pub", "/x", "std_msgs/msg/String", "--max-wait-time-secs=-1"],
    ["topic", "hz", "/x", "--duration", "nan"],
    ["service", "call", "/x", "std_srvs/srv/Trigger", "--timeout", "nan"],
    ["action", "send_goal", "/x", "test_msgs/action/Fibonacci", "--timeout", "inf"],
    ["node", "info", "/x", "--timeout", "-2"],
    ["param", "get", "/x", "p", "--timeout", "nan"],
    ["node", "list", "--spin-time", "nan"],
    ["mission", "--duration", "inf"],
])
def test_bad_numbers_are_usage_errors(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        build_parser().parse_args(argv)
    assert exit_info.value.code == 2
    assert "must be a finite number" in capsys.readouterr().err


def test_good_numbers_parse():
    args = build_parser().parse_args(["bag", "play", "b", "--start-offset", "1.5", "--clock",
                                      "50"])
    assert (args.start_offset, args.clock) == (1.5, 50.0)


def test_a_negative_truncate_length_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exit_info:
        build_parser().parse_args(["topic", "echo", "/chatter", "-l", "-1"])
    assert exit_info.value.code == 2 and "must be an integer >= 0" in capsys.readouterr().err


@pytest.mark.parametrize("verb", ["hz", "bw"])
def test_a_window_below_one_is_a_usage_error(verb, capsys):
    with pytest.raises(SystemExit) as exit_info:
        build_parser().parse_args(["topic", verb, "/x", "-w", "-2"])
    assert exit_info.value.code == 2 and "must be an integer > 0" in capsys.readouterr().err


def test_a_hanging_ros_teardown_does_not_keep_a_finished_command_alive():
    """A `nao param set` printed its success and then did not exit for 60 s: the teardown
    has TEARDOWN_TIMEOUT, then the process ends with the command's exit code."""
    import subprocess
    import sys
    import time

    script = """
import sys, time, rclpy
from nao_bringup.cli import _graph
_graph.TEARDOWN_TIMEOUT = 1.0
rclpy.try_shutdown = lambda: time.sleep(600)  # a teardown that never returns
sys.exit(_graph.run_with_node("test", lambda session: (print("done", flush=True), 3)[1]))
"""
    started = time.monotonic()
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            timeout=60)
    assert time.monotonic() - started < 30
    assert result.returncode == 3 and result.stdout == "done\n", result.stderr
    assert "teardown did not finish" in result.stderr


def test_the_cli_discovers_this_machine_only_unless_told(monkeypatch):
    from nao_bringup.cli.main import main

    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    assert main(["interface", "list", "-m"]) == 0
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")  # the user's choice stays
    assert main(["interface", "list", "-m"]) == 0
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
