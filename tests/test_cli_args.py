"""``feedsim.cli.args``: the shared number parsers, their one wording, and a light ``feedsim --help``."""

from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

from feedsim.cli import args
from feedsim.errors import InputError


def _message(parser, text: str) -> str:
    with pytest.raises(argparse.ArgumentTypeError) as exc:
        parser(text)
    return str(exc.value)


@pytest.mark.parametrize(
    ("parser", "text", "message"),
    [
        (args.finite(), "abc", "expected a number, got 'abc'"),
        (args.finite(), "nan", "must be finite, got 'nan'"),
        (args.finite(), "-inf", "must be finite, got '-inf'"),
        (args.real(0.1, 10_000.0, unit="Hz"), "0", "must be in [0.1, 10000] Hz, got 0"),
        (args.real(0.0, 1.0, lo_open=True), "0", "must be in (0, 1], got 0"),
        (args.real(0.0, 1.0, hi_open=True), "1", "must be in [0, 1), got 1"),
        (args.positive(unit="m"), "-1", "must be > 0 m, got -1"),
        (args.non_negative(), "-0.5", "must be >= 0, got -0.5"),
        (args.real(hi=5.0, hi_open=True), "5", "must be < 5, got 5"),
        (args.integer(1, 40), "0", "must be in [1, 40], got 0"),
        (args.integer(1, 40), "1.5", "expected an integer, got '1.5'"),
        (args.positive_int(), "0", "must be >= 1, got 0"),
        (args.seed(), "-1", "must be in [0, 2^63 - 1], got -1"),
        (args.seed(), str(2**63), f"must be in [0, 2^63 - 1], got {2**63}"),
        (args.one_of((3, 4, 6)), "1", "must be 3, 4 or 6, got '1'"),
        (args.one_of({1: "clamped-free", 2: "hinged"}), "x", "must be 1 (clamped-free) or 2 (hinged), got 'x'"),
        (args.pair(), "0.01", "expected two numbers A,B, got '0.01'"),
        (args.pair(), "2,1", "need A < B, got '2,1'"),
        (args.pair(), "nan,1", "must be finite, got 'nan'"),
        (args.pair(0.0, 3.0, lo_open=True), "0,1", "must be in (0, 3], got 0"),
        (args.numbers(3, "X,Y,Z"), "0,0", "expected three numbers X,Y,Z, got '0,0'"),
    ],
)
def test_bad_values_have_one_wording(parser, text, message):
    assert _message(parser, text) == message


@pytest.mark.parametrize(
    ("parser", "text", "value"),
    [
        (args.real(0.0, 1.0, lo_open=True), "1", 1.0),  # a closed end is allowed
        (args.real(0.0, 1.0), "0", 0.0),
        (args.seed(), str(2**63 - 1), 2**63 - 1),
        (args.integer(), " 7 ", 7),
        (args.one_of((3, 4, 6)), "4", 4),
        (args.pair(), "-0.005,0.02", (-0.005, 0.02)),
        (args.numbers(3, "X,Y,Z"), "1,2,3", (1.0, 2.0, 3.0)),
    ],
)
def test_good_values_parse(parser, text, value):
    assert parser(text) == value


def test_handler_time_checks_name_the_flag():
    with pytest.raises(InputError, match=r"^--grid: must be in \[5, 15\], got 3$"):
        args.within("--grid", 3, 5, 15)
    assert args.within("--grid", 5, 5, 15) == 5
    with pytest.raises(InputError, match=r"^--com: expected three numbers X,Y,Z, got '0,0'$"):
        args.parse("--com", "0,0", args.numbers(3, "X,Y,Z"))


def test_argparse_names_the_flag_in_one_line(capsys):
    from feedsim.cli import main

    assert main(["run", "drop-test", "--tf-rate", "nan"]) == 2
    err = capsys.readouterr().err
    assert err == "error: feedsim run: argument --tf-rate: must be finite, got 'nan'\n"


def test_help_does_not_import_mujoco():
    # building every family's parser (what `feedsim --help` does) must stay free of MuJoCo
    code = (
        "import sys\n"
        "from feedsim.cli import build_parser\n"
        "build_parser()\n"
        "print(sorted(m for m in ('mujoco', 'dm_control') if m in sys.modules))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert r.stdout.strip() == "[]", r.stdout + r.stderr


def test_a_comma_list_starting_with_a_minus_is_taken_as_the_option_value():
    # argparse alone rejects `--h-range -0.005,0.01` ("expected one argument"): the list looks like an option.
    from feedsim.cli import build_parser
    from feedsim.cli.args import attach_negative_lists

    argv = ["throw", "design", "1jag-triangle", "--edge", "1", "--h-range", "-0.005,0.01"]
    assert attach_negative_lists(argv)[-1] == "--h-range=-0.005,0.01"
    args = build_parser().parse_args(attach_negative_lists(argv))
    assert args.h_range == pytest.approx((-0.005, 0.01), abs=0.0)  # parsed exactly, no rounding involved
    # a lone negative number, a short option and a positional stay as they were
    assert attach_negative_lists(["--x", "-1", "-v", "-1,2"]) == ["--x", "-1", "-v", "-1,2"]
