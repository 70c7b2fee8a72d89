"""The ``nao`` CLI's argument checks: bad numbers end with argparse's usage error (exit 2)
naming the option, never with a traceback later."""

from __future__ import annotations

import pytest

from nao_bringup.cli.main import build_parser


@pytest.mark.parametrize("argv", [
    ["bag", "play", "b", "--start-offset", "inf"],
    ["bag", "play", "b", "--start-offset", "nan"],
    ["bag", "play", "b", "--start-offset", "-1"],
    ["bag", "play", "b", "--clock", "inf"],
    ["bag", "play", "b", "--clock", "0"],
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
