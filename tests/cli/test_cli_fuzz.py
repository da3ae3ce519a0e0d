"""Fuzzing the command line: random and mutated instance and plan files fed to every command.

Whatever the file holds, a command ends with exit code 0 or 1 and nothing on stderr, or with
exit code 2 and exactly one ``error:`` line, never a traceback, an internal error (exit 70)
or a hang (each run is stopped by an alarm after ``ALARM_SECONDS``).
"""

from __future__ import annotations

import copy
import json
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rearrange import examples
from rearrange.cli import main

ALARM_SECONDS = 60
PLAN = json.loads(examples.path("swap-and-shift", "plan").read_text())
INSTANCE = PLAN["instance"]
POLYGON = json.loads(examples.path("l-with-post").read_text())

FUZZ = settings(
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


class Hang(BaseException):
    """A command outlived its alarm (a BaseException, so no ``except Exception`` eats it)."""


@contextmanager
def alarm(seconds: int) -> Iterator[None]:
    def ring(signum: int, frame: object) -> None:
        raise Hang(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, ring)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def run_cli(capsys: pytest.CaptureFixture[str], args: list[str]) -> tuple[int, str, str]:
    with alarm(ALARM_SECONDS):
        code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def assert_clean_outcome(args: list[str], code: int, err: str) -> None:
    """Exit 0/1 with a silent stderr, or exit 2 with exactly one ``error:`` line."""
    assert "Traceback" not in err, (args, err)
    assert "internal error" not in err, (args, err)
    if code in (0, 1):
        assert err == "", (args, code, err)
    else:
        assert code == 2, (args, code, err)
        assert err.count("\n") == 1 and err.startswith("error: "), (args, err)


# ------------------------------------------------------------------------------ strategies
EXTREME_NUMBERS = st.sampled_from(
    [0, -0.0, 1, -1, 0.5, 1e-320, 5e-324, 1e-200, 1e-100, 1e-16, 1e9, 1e10, 1e100, 1e101,
     1e155, 1e300, 1.7976931348623157e308, 2**53 + 1, 10**30, -(10**200), True, False]
)  # fmt: skip
NUMBERS = st.one_of(
    EXTREME_NUMBERS,
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=False, allow_infinity=False, width=64),
)
LEAVES = st.one_of(st.none(), st.booleans(), NUMBERS, st.text(max_size=8))
JSON_VALUES = st.recursive(
    LEAVES,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=4)
    ),
    max_leaves=12,
)


def paths_in(value: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path (keys and indices) to a value inside ``value``."""
    out = [prefix]
    if isinstance(value, dict):
        for k, v in value.items():
            out += paths_in(v, (*prefix, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            out += paths_in(v, (*prefix, i))
    return out


@st.composite
def mutated(draw: st.DrawFn, base: dict[str, Any]) -> dict[str, Any]:
    """``base`` with one to three of its values replaced, removed or given a sibling."""
    data = copy.deepcopy(base)
    for _ in range(draw(st.integers(1, 3))):
        paths = paths_in(data)[1:]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = data
        for key in path[:-1]:
            parent = parent[key]
        key = path[-1]
        action = draw(st.sampled_from(["replace", "number", "remove", "add", "grow"]))
        if action == "replace":
            parent[key] = draw(JSON_VALUES)
        elif action == "number":
            parent[key] = draw(NUMBERS)
        elif action == "remove":
            del parent[key]
        elif action == "add" and isinstance(parent, dict):
            parent[draw(st.text(max_size=6))] = draw(JSON_VALUES)
        elif action == "grow" and isinstance(parent, list):
            parent.append(copy.deepcopy(parent[key]))
    return data


def to_text(value: Any) -> str:
    return json.dumps(value, allow_nan=True)


@st.composite
def mangled_text(draw: st.DrawFn, base: dict[str, Any]) -> str:
    """A valid file's text cut short, with characters replaced, or nested very deep."""
    text = json.dumps(base)
    action = draw(st.sampled_from(["truncate", "splice", "nest", "nan"]))
    if action == "truncate":
        return text[: draw(st.integers(0, len(text)))]
    if action == "splice":
        at = draw(st.integers(0, len(text)))
        junk = draw(st.text(alphabet='[]{}",:0123456789e-.tfnul \\', max_size=12))
        return text[:at] + junk + text[at + draw(st.integers(0, 5)) :]
    if action == "nest":
        depth = draw(st.integers(60, 5000))
        return text.replace('"moves": [', '"moves": ' + "[" * depth, 1) + "]" * depth
    return text.replace("1", draw(st.sampled_from(["NaN", "Infinity", "-Infinity", "1e999"])), 1)


FILES = st.one_of(
    mutated(INSTANCE).map(to_text),
    mutated(POLYGON).map(to_text),
    mutated(PLAN).map(to_text),
    mangled_text(INSTANCE),
    mangled_text(PLAN),
    JSON_VALUES.map(to_text),
    st.binary(max_size=64).map(lambda b: b.decode("latin-1")),
)


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8", errors="surrogateescape")
    return path


# -------------------------------------------------------------------------------- the tests
@FUZZ
@given(text=FILES)
def test_check_never_crashes(tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str) -> None:
    f = write(tmp_path, "fuzz.json", text)
    for args in (["check", str(f)], ["check", str(examples.path("swap-and-shift", "plan")),
                                      "--instance", str(f)]):  # fmt: skip
        code, _, err = run_cli(capsys, args)
        assert_clean_outcome(args, code, err)


@FUZZ
@given(text=FILES, command=st.sampled_from([["graph"], ["graph", "--json"]]))
def test_graph_never_crashes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, command: list[str]
) -> None:
    args = [*command, str(write(tmp_path, "fuzz.json", text))]
    code, _, err = run_cli(capsys, args)
    assert_clean_outcome(args, code, err)


@FUZZ
@given(text=FILES, planner=st.sampled_from(["dfs_dp", "mrs", "fmrs", "informed", "clearing"]))
def test_solve_never_crashes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, planner: str
) -> None:
    f = write(tmp_path, "fuzz.json", text)
    args = ["solve", str(f), "-p", planner, "-t", "2", "-o", str(tmp_path / "plan.json")]
    code, _, err = run_cli(capsys, args)
    assert_clean_outcome(args, code, err)
    if code in (0, 1):  # whatever was solved checks valid
        code, out, err = run_cli(
            capsys, ["check", str(tmp_path / "plan.json"), "--instance", str(f)]
        )
        assert code == 0, out


@settings(FUZZ, max_examples=15)
@given(text=FILES, suffix=st.sampled_from([".png", ".svg", ".gif"]))
def test_render_never_crashes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, suffix: str
) -> None:
    out = tmp_path / f"picture{suffix}"
    args = ["render", str(write(tmp_path, "fuzz.json", text)), "-o", str(out), "--width", "160"]
    code, _, err = run_cli(capsys, args)
    assert_clean_outcome(args, code, err)
    assert not list(tmp_path.glob("*.part*"))
    out.unlink(missing_ok=True)


OPTION_VALUES = st.one_of(
    NUMBERS.map(lambda v: str(v) if not isinstance(v, bool) else str(v).lower()),
    st.sampled_from(["", "-1", "nan", "inf", "-inf", "1e309", "0x10", "１", "9" * 400]),
    st.text(max_size=6),
)


@FUZZ
@given(
    objects=OPTION_VALUES,
    density=OPTION_VALUES,
    extra=st.lists(
        st.tuples(st.sampled_from(["--width", "--height", "--buffers", "--seed"]), OPTION_VALUES),
        max_size=2,
    ),
)
def test_generate_never_crashes(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    objects: str,
    density: str,
    extra: list[tuple[str, str]],
) -> None:
    args = ["generate", "--objects", objects, "--density", density]
    for flag, value in extra:
        args += [flag, value]
    code, _, err = run_cli(capsys, args)
    assert_clean_outcome(args, code, err)


@FUZZ
@given(
    command=st.sampled_from(["schema", "solve", "render", "check", "graph", "planners"]),
    words=st.lists(
        st.one_of(
            st.sampled_from(["-p", "--param", "-o", "-t", "--example", "--fps", "--duration",
                             "--instance", "--json", "plan", "instance", "swap-and-shift", "="]),
            OPTION_VALUES,
        ),
        max_size=5,
    ),
)  # fmt: skip
def test_random_arguments_never_crash(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str, words: list[str]
) -> None:
    # outputs land in tmp_path: run from there so stray names do not litter the checkout
    import os

    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        args = [command, *words]
        if command == "solve":
            args += ["-t", "2"]
        code, _, err = run_cli(capsys, args)
    finally:
        os.chdir(cwd)
    assert "Traceback" not in err and "internal error" not in err, (args, err)
    assert code in (0, 1, 2), (args, code, err)
    if code == 2 and err:  # bare "--help"-style exits print help on stdout instead
        assert err.count("\n") == 1 and err.startswith("error: "), (args, err)
