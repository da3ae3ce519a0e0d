"""The package's layout stays readable: import layers, no import cycles, small modules.

The layer contracts live in ``pyproject.toml`` (``[tool.importlinter]``); this test runs them
and adds what import-linter does not check: no cycle between any two modules, counting
function-level imports (which hide cycles from a reader), and no module over
:data:`MAX_LINES` lines.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from collections import Counter
from graphlib import CycleError, TopologicalSorter
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "rearrange"
MAX_LINES = 620


def test_import_layer_contracts_hold() -> None:
    lint = Path(sys.executable).with_name("lint-imports")
    out = subprocess.run(
        [str(lint), "--config", str(ROOT / "pyproject.toml")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]


def test_no_import_cycles_even_through_function_level_imports() -> None:
    graph = grimp.build_graph("rearrange", exclude_type_checking_imports=True, cache_dir=None)
    deps: dict[str, set[str]] = {}
    for module in graph.modules:
        imported = graph.find_modules_directly_imported_by(module)
        # a package's __init__ re-exporting its own submodules is not a cycle a reader trips on
        deps[module] = {m for m in imported if not module.startswith(m + ".")}
    try:
        tuple(TopologicalSorter(deps).static_order())
    except CycleError as err:
        pytest.fail(f"import cycle: {' -> '.join(err.args[1])}")


def test_modules_stay_small() -> None:
    big = {
        str(p.relative_to(PACKAGE.parent)): n
        for p in PACKAGE.rglob("*.py")
        if (n := len(p.read_text().splitlines())) > MAX_LINES
    }
    assert not big, f"modules over {MAX_LINES} lines: {big}"


def test_test_names_are_unique_within_each_file() -> None:
    for path in (ROOT / "tests").rglob("test_*.py"):
        names = Counter(
            node.name
            for node in ast.parse(path.read_text()).body
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
            and node.name.startswith("test_")
        )
        dup = [n for n, c in names.items() if c > 1]
        assert not dup, f"{path.name}: tests defined twice (the first is silently lost): {dup}"
