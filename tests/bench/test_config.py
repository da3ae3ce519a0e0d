"""Sweep configuration: the TOML schema, its one-line errors, and the task list it expands to."""

from __future__ import annotations

import pytest
from bench_helpers import planner_block
from hypothesis import given, settings
from hypothesis import strategies as st

from rearrange.bench.config import ConfigError, load_config, parse_config

BASE = 'name = "t"\ntime_limit = 2\n'
GEN = "[[instances]]\nobjects = [5, 10]\ndensity = [0.1, 0.2]\ncount = 3\nseed = 7\n"


def cfg(text: str, **kw):
    return parse_config(text, "c.toml", check_planners=kw.pop("check", False), **kw)


def test_tasks_are_the_cross_product_in_a_stable_order():
    c = cfg(BASE + "repetitions = 2\n" + planner_block("a") + planner_block("b") + GEN)
    tasks = c.tasks()
    assert len(tasks) == 2 * 2 * 3 * 2 * 2
    assert len({t.key for t in tasks}) == len(tasks)
    assert tasks[0].instance["id"] == "n5-d0.1-s7" and tasks[0].seed == 0
    assert [t.key for t in c.tasks()] == [t.key for t in tasks]
    assert tasks[0].time_limit == 2 and tasks[0].grace == 2.0  # default max(2, 10 %)


def test_seeds_labels_and_params():
    c = cfg(
        BASE
        + "seeds = [3, 9]\n"
        + planner_block("dfs_dp", params="{ pruning = false }")
        + planner_block("dfs_dp", label="plain", params="{ pruning = false }")
        + GEN
    )
    assert c.run_seeds == [3, 9]
    assert [p.key for p in c.planners] == ["dfs_dp[pruning=false]", "plain"]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("time_limit = 1\n" + planner_block("a") + GEN, "c.toml: missing field 'name'"),
        (BASE.replace("2", "-1") + planner_block("a") + GEN, "time_limit: Input should be greater"),
        (BASE + "colour = 1\n" + planner_block("a") + GEN, "unknown field 'colour'"),
        (BASE + GEN, "missing field 'planners'"),
        (BASE + planner_block("a"), "missing field 'instances'"),
        (BASE + planner_block("a") + planner_block("a") + GEN, "planners[1] has the same label"),
        (BASE + "[[planners]]\nlabel = 'x'\n" + GEN, "missing field 'planners[0].name'"),
        (
            BASE + planner_block("a") + GEN.replace("[0.1, 0.2]", "[0.1, 1.5]"),
            "instances[0].density[1] must be between 0 and 1",
        ),
        (
            BASE + planner_block("a") + GEN.replace("count = 3", "count = 0"),
            "instances[0].count: Input should be greater than or equal to 1",
        ),
        (
            BASE + planner_block("a") + "[[instances]]\nfiles = ['x']\nobjects = [3]\n",
            "instances[0] has both 'files' and 'objects'",
        ),
        (BASE + planner_block("a") + "[[instances]]\ncount = 3\n", "instances[0] needs either"),
        (BASE + planner_block("a") + GEN + "[report]\nsplit_by = 'zz'\n", "report.split_by"),
        (BASE + planner_block("a") + GEN + "[report]\nsuccess = ['won']\n", "unknown status"),
        (
            BASE + planner_block("a") + GEN + "[report]\nreference = ['b']\n",
            "report.reference[0] names 'b', which is no planner label",
        ),
        (BASE + "seeds = [1, 1]\n" + planner_block("a") + GEN, "seeds must not repeat"),
        ("name = \n", "c.toml is not valid TOML"),
    ],
)
def test_errors_are_one_line_naming_the_field(text, expected):
    with pytest.raises(ConfigError) as err:
        cfg(text)
    msg = str(err.value)
    assert expected in msg
    assert "\n" not in msg


def test_unknown_planner_is_named_with_the_registered_ones():
    with pytest.raises(ConfigError, match=r"planners\[1\]\.name: unknown planner 'nope_zz'"):
        cfg(BASE + planner_block("dfs_dp") + planner_block("nope_zz") + GEN, check=True)


def test_bad_planner_parameter_is_named():
    text = BASE + 'imports = ["rearrange.bench.fakes"]\n'
    text += planner_block("bench_echo", params="{ extra = 1, colour = 2 }") + GEN
    with pytest.raises(ConfigError, match=r"planners\[0\]\.params: .*no parameter 'colour'"):
        cfg(text, check=True)


def test_failing_import_is_named():
    with pytest.raises(ConfigError, match=r"imports\[0\]: cannot import 'no_such_mod_zz'"):
        cfg(BASE + 'imports = ["no_such_mod_zz"]\n' + planner_block("a") + GEN, check=True)


def test_instance_files_relative_to_the_config(tmp_path):
    from rearrange.generation import generate_instance

    (tmp_path / "inst").mkdir()
    for s in range(3):
        generate_instance(3, 0.1, seed=s).save(tmp_path / "inst" / f"i{s}.json")
    path = tmp_path / "c.toml"
    path.write_text(BASE + planner_block("a") + "[[instances]]\nfiles = ['inst/*.json']\n")
    c = load_config(path, check_planners=False)
    assert [s["id"] for s in c.instance_specs()] == ["inst/i0.json", "inst/i1.json", "inst/i2.json"]
    path.write_text(BASE + planner_block("a") + "[[instances]]\nfiles = ['none/*.json']\n")
    with pytest.raises(ConfigError, match=r"instances\[0\]\.files\[0\]: 'none/\*\.json' matches"):
        load_config(path, check_planners=False)
    (tmp_path / "inst" / "bad.json").write_text("{}")
    path.write_text(BASE + planner_block("a") + "[[instances]]\nfiles = ['inst/*.json']\n")
    with pytest.raises(ConfigError, match=r"instances\[0\]\.files: .*bad\.json: missing field"):
        load_config(path, check_planners=False)


def test_unreadable_config():
    with pytest.raises(ConfigError, match=r"cannot read /no/such\.toml"):
        load_config("/no/such.toml")


@settings(max_examples=60, deadline=None)
@given(
    blocks=st.lists(
        st.tuples(
            st.lists(st.integers(1, 4), min_size=1, max_size=3),
            st.lists(st.sampled_from([0.1, 0.2, 0.10000000001]), min_size=1, max_size=3),
            st.integers(1, 5),
            st.integers(0, 6),
            st.sampled_from([1000.0, 500.0]),
        ),
        min_size=1,
        max_size=4,
    )
)
def test_counting_the_instances_agrees_with_listing_them(blocks):
    text = 'name = "t"\ntime_limit = 1\n[[planners]]\nname = "p"\n'
    for objects, density, count, seed, width in blocks:
        text += (
            f"[[instances]]\nobjects = {objects}\ndensity = {density}\ncount = {count}\n"
            f"seed = {seed}\nwidth = {width}\n"
        )
    cfg = parse_config(text, check_planners=False)
    assert cfg.count_instances() == len(cfg.instance_specs())
    assert cfg.count_runs() == len(cfg.tasks())


def test_a_huge_sweep_is_counted_without_listing_it():
    text = 'name = "t"\ntime_limit = 1\n[[planners]]\nname = "p"\n'
    text += "[[instances]]\nobjects = [5, 6]\ndensity = [0.1]\ncount = 100000000\n"
    text += "[[instances]]\nobjects = [5]\ndensity = [0.1]\ncount = 10\nseed = 99999995\n"
    cfg = parse_config(text, check_planners=False)
    assert cfg.count_instances() == 200_000_005
    first = next(cfg.iter_tasks())
    assert first.instance["id"] == "n5-d0.1-s0"
