"""The shipped presets reproduce the paper's experiments; their quick variants stay small."""

from __future__ import annotations

import pytest

from rearrange.bench.config import PRESETS, ConfigError, load_preset, preset_text


def planners(c):
    return [(p.name, p.params) for p in c.planners]


def cells(c):
    g = c.instances[0]
    return g.objects, g.density, g.count, g.width, g.height


def test_paper_monotone():
    c = load_preset("paper-monotone", check_planners=False)
    assert cells(c) == ([10, 20, 30, 50, 100], [0.1, 0.15, 0.2], 20, 1000.0, 1000.0)
    assert planners(c) == [
        ("dfs_dp", {}),
        ("dfs_dp", {"pruning": False}),
        ("mrs", {}),
        ("fmrs", {}),
        ("ip", {}),
    ]
    assert c.time_limit == 30
    assert set(c.report.success) == {"solved", "proved_infeasible"}
    assert c.report.reference == ["dfs_dp (plain)", "mrs"]


def test_paper_nonmonotone():
    c = load_preset("paper-nonmonotone", check_planners=False)
    objects, density, count, *_ = cells(c)
    assert objects == [5, 8, 10, 13, 15, 18, 20] and density == [0.225] and count >= 20
    names = [p.name for p in c.planners]
    assert names == [
        "informed",
        "edfs_dp",
        "rrt_mrs",
        "rrt_fmrs",
        "rrt_dfs_dp",
        "supernode_rrt",
        "brute_force",
    ]
    assert c.report.split_by == "brute_force" and c.time_limit == 300


def test_paper_density():
    c = load_preset("paper-density", check_planners=False)
    objects, density, count, *_ = cells(c)
    assert objects == [10] and count == 50 and len(density) >= 10
    assert [p.name for p in c.planners] == ["dfs_dp"] and c.report.density_figure


@pytest.mark.parametrize("name", PRESETS)
def test_quick_variants_are_small(name):
    full = load_preset(name, check_planners=False)
    quick = load_preset(name, quick=True, check_planners=False)
    assert [p.key for p in quick.planners] == [p.key for p in full.planners]
    assert quick.report == full.report
    # a few minutes on 2 cores even if every run took its whole limit ... nearly
    assert len(quick.tasks()) * quick.time_limit / 2 <= 400
    assert len(quick.tasks()) < len(full.tasks()) / 5


def test_unknown_preset():
    with pytest.raises(ConfigError, match="unknown preset 'x'"):
        preset_text("x")
