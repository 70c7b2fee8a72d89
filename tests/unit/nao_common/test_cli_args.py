"""argparse number types: finite, in range, and a usage error (exit 2) otherwise."""

from __future__ import annotations

import argparse

import pytest

from nao_common.cli_args import (
    non_negative_int,
    non_negative_number,
    positive_int,
    positive_number,
)


@pytest.mark.parametrize(("kind", "good", "bad"), [
    (positive_number, {"0.5": 0.5, "3": 3.0, "1e-3": 1e-3}, ["0", "-1", "nan", "inf", "-inf"]),
    (non_negative_number, {"0": 0.0, "2.5": 2.5}, ["-0.1", "nan", "inf"]),
    (positive_int, {"1": 1, "42": 42}, ["0", "-3"]),
    (non_negative_int, {"0": 0, "7": 7}, ["-1"]),
])
def test_values_in_range_pass_and_others_are_refused(kind, good, bad):
    for text, value in good.items():
        assert kind(text) == value and type(kind(text)) is type(value)
    for text in bad:
        with pytest.raises(argparse.ArgumentTypeError, match=f"got {text}"):
            kind(text)


def test_an_option_with_a_bad_value_is_a_usage_error(capsys):
    parser = argparse.ArgumentParser(prog="nao")
    parser.add_argument("--timeout", type=positive_number)
    parser.add_argument("--count", type=positive_int)
    assert parser.parse_args(["--timeout", "2", "--count", "3"]).timeout == 2.0
    for args in (["--timeout", "nan"], ["--count", "1.5"], ["--count", "0"]):
        with pytest.raises(SystemExit) as stop:
            parser.parse_args(args)
        assert stop.value.code == 2
        assert "argument --" in capsys.readouterr().err
