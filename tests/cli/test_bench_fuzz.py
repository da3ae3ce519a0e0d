"""Fuzzing `rearrange bench` and `rearrange report` with random and mutated inputs.

Sweep files (random TOML over the schema's keys with values of every type, and valid files
with bytes deleted, inserted, duplicated or replaced) go to ``bench --dry-run`` and
``bench --show-config``; results folders (random rows and configurations, and a valid store
mutated) go to ``report`` and ``bench --resume``.  Every command must end with exit code 0,
or 2 and exactly one line on stderr, never a traceback; a store that ``--resume`` refuses
is left byte for byte as it was.  A guard alarm turns a hang into a failure.
"""

from __future__ import annotations

import contextlib
import json
import math
import signal
from collections.abc import Iterator
from pathlib import Path

import pytest
from cli_helpers import run
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rearrange.bench.store import COLUMNS

# every test leaves the planner registry as it found it (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("forget_test_doubles")

FUZZ = settings(
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

VALID_SWEEP = """name = "fuzz"
time_limit = 0.5
grace = 0.5
imports = ["rearrange.bench.fakes"]
solver = "rearrange.bench.fakes:solve"
[[planners]]
name = "bench_echo"
params = {extra = 1}
[[instances]]
objects = [3]
density = [0.1]
count = 1
[report]
success = ["solved"]
"""


class Hung(Exception):
    """The command did not return within the guard time."""


@contextlib.contextmanager
def hang_guard(seconds: float = 120.0) -> Iterator[None]:
    """Fail (rather than hang the suite) if the block runs longer than ``seconds``."""

    def bite(signum: int, frame: object) -> None:
        raise Hung(f"no answer within {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, bite)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def assert_clean(code: int, err: str) -> None:
    """Exit 0, or exit 2 with one ``error:`` line; never a traceback."""
    assert "Traceback" not in err, err
    assert code in (0, 2), (code, err)
    if code == 2:
        assert err.count("\n") == 1 and err.startswith("error: "), err


# ---------------------------------------------------------------------- sweep files
scalars = st.one_of(
    st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.text(max_size=12),
    st.sampled_from(["bench_echo", "dfs_dp", "solved", "*.json", "**/*.json", "x:y", ""]),
)
values = st.one_of(scalars, st.lists(scalars, max_size=4))


def toml_value(v: object) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


TOP = ["name", "description", "time_limit", "grace", "memory_limit", "log_limit",
       "repetitions", "seed", "seeds", "solver", "zzz"]  # fmt: skip
PLANNER = ["name", "label", "params", "n_buffers", "zzz"]
INSTANCE = ["objects", "density", "count", "seed", "width", "height", "buffers", "files", "zzz"]
REPORT = ["success", "split_by", "density_figure", "reference", "zzz"]
IMPORTS = st.lists(st.sampled_from(["rearrange.bench.fakes", "rearrange.no_such", "os.path"]))


def table(keys: list[str]) -> st.SearchStrategy[dict[str, object]]:
    return st.dictionaries(st.sampled_from(keys), values, max_size=len(keys))


@st.composite
def random_sweep(draw: st.DrawFn) -> str:
    lines = [f"{k} = {toml_value(v)}" for k, v in draw(table(TOP)).items()]
    if draw(st.booleans()):
        lines.append(f"imports = {toml_value(draw(IMPORTS))}")
    for _ in range(draw(st.integers(0, 2))):
        lines.append("[[planners]]")
        lines += [f"{k} = {toml_value(v)}" for k, v in draw(table(PLANNER)).items()]
    for _ in range(draw(st.integers(0, 2))):
        lines.append("[[instances]]")
        lines += [f"{k} = {toml_value(v)}" for k, v in draw(table(INSTANCE)).items()]
    if draw(st.booleans()):
        lines.append("[report]")
        lines += [f"{k} = {toml_value(v)}" for k, v in draw(table(REPORT)).items()]
    return "\n".join(lines) + "\n"


@st.composite
def mutated(draw: st.DrawFn, original: bytes) -> bytes:
    """``original`` with one to four byte-level edits."""
    data = bytearray(original)
    for _ in range(draw(st.integers(1, 4))):
        pos = draw(st.integers(0, len(data)))
        kind = draw(st.sampled_from(["delete", "insert", "replace", "duplicate", "number"]))
        if kind == "delete":
            del data[pos : pos + draw(st.integers(1, 30))]
        elif kind == "insert":
            data[pos:pos] = draw(st.binary(min_size=1, max_size=8))
        elif kind == "replace" and pos < len(data):
            data[pos] = draw(st.integers(0, 255))
        elif kind == "duplicate":
            end = min(len(data), pos + draw(st.integers(1, 60)))
            data[pos:pos] = data[pos:end]
        elif kind == "number":
            big = str(draw(st.sampled_from([0, -1, 10**6, 10**18, 2**64, 10**400])))
            data[pos:pos] = big.encode()
    return bytes(data)


sweep_files = st.one_of(
    random_sweep().map(str.encode),
    mutated(VALID_SWEEP.encode()),
    st.binary(max_size=64),
)


@FUZZ
@given(data=sweep_files, option=st.sampled_from(["--dry-run", "--show-config"]))
def test_sweep_files_give_an_answer_or_one_line(capsys, tmp_path, data, option):
    path = tmp_path / "sweep.toml"
    path.write_bytes(data)
    with hang_guard():
        code, _, err = run(capsys, "bench", str(path), option, "-o", str(tmp_path / "o"))
    assert_clean(code, err)
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------------- results folders
cells = st.one_of(
    st.none(),
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.text(max_size=8),
    st.sampled_from(["solved", "timeout", "infeasible", "error", "a", "b"]),
    st.lists(st.integers(), max_size=2),
)


@st.composite
def random_rows(draw: st.DrawFn) -> bytes:
    rows = []
    for i in range(draw(st.integers(0, 6))):
        row = draw(st.dictionaries(st.sampled_from([*COLUMNS, "zeta"]), cells, max_size=10))
        if draw(st.booleans()):
            row.update(run_key=f"k{i}", planner=draw(st.sampled_from(["a", "b"])))
            row["status"] = draw(st.sampled_from(["solved", "timeout", "infeasible"]))
        rows.append(row)
    return "".join(json.dumps(r) + "\n" for r in rows).encode()


def valid_rows() -> bytes:
    out = []
    for i, (planner, status) in enumerate([("a", "solved"), ("b", "timeout"), ("a", "error")]):
        out.append(
            {
                "experiment": "fuzz",
                "run_key": f"n3-d0.1-s{i}|{planner}|0",
                "instance_id": f"n3-d0.1-s{i}",
                "n_objects": 3 + i,
                "density": 0.1,
                "planner": planner,
                "status": status,
                "time": 0.2,
                "time_limit": 0.5,
                "transfers": 4,
                "additional_actions": 1,
                "buffers_used": 1,
                "seed": 0,
            }
        )
    return "".join(json.dumps(r) + "\n" for r in out).encode()


VALID_CONFIG = json.dumps(
    {"name": "fuzz", "planners": [{"name": "a"}, {"name": "b"}], "report": {"success": ["solved"]}}
).encode()

configs = st.one_of(
    st.just(VALID_CONFIG),
    mutated(VALID_CONFIG),
    st.builds(
        lambda d: json.dumps(d).encode(),
        st.dictionaries(st.sampled_from(["name", "report", "planners", "x"]), cells | values),
    ),
    st.binary(max_size=40),
)
stores = st.one_of(random_rows(), mutated(valid_rows()), st.just(valid_rows()))


@FUZZ
@given(rows=stores, config=st.none() | configs)
def test_results_folders_give_a_report_or_one_line(capsys, tmp_path, rows, config):
    folder = tmp_path / "res"
    folder.mkdir(exist_ok=True)
    (folder / "runs.jsonl").write_bytes(rows)
    cfg = folder / "config.json"
    if config is None:
        cfg.unlink(missing_ok=True)
    else:
        cfg.write_bytes(config)
    with hang_guard():
        code, _, err = run(capsys, "report", str(folder), "-o", str(tmp_path / "fig"))
    assert_clean(code, err)


@settings(FUZZ, max_examples=15)
@given(rows=st.one_of(mutated(valid_rows()), random_rows()))
def test_resume_refuses_a_bad_store_without_touching_it(capsys, tmp_path, rows):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(VALID_SWEEP)
    folder = tmp_path / "res"
    folder.mkdir(exist_ok=True)
    for stale in folder.iterdir():
        if stale.is_file():
            stale.unlink()
    (folder / "runs.jsonl").write_bytes(rows)
    with hang_guard():
        code, _, err = run(capsys, "bench", str(sweep), "-o", str(folder), "--resume",
                           "--no-progress")  # fmt: skip
    assert_clean(code, err)
    if code == 2:
        assert (folder / "runs.jsonl").read_bytes() == rows
        assert not (folder / "config.json").exists()


def test_the_guard_catches_a_hang():
    import time

    with pytest.raises(Hung), hang_guard(0.2):
        time.sleep(5)


__all__ = ["Path"]
