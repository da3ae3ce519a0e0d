"""render_to_file: the suffix picks the kind; bad requests fail with one clear reason."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image

from rearrange import examples
from rearrange.instance import Instance
from rearrange.plan import Plan, parse_plan
from rearrange.viz import RenderError, check_output, render_to_file, still_figure


@pytest.mark.parametrize("name", ["a.jpg", "a", "a.png.txt", "movie.avi"])
def test_unknown_suffix_is_refused(swap: Instance, tmp_path: Path, name: str) -> None:
    with pytest.raises(RenderError, match=r"use \.png, \.svg, \.pdf, \.gif or \.mp4"):
        render_to_file(swap, tmp_path / name)
    assert not list(tmp_path.iterdir())


def test_suffix_is_case_insensitive_and_directory_must_exist(tmp_path: Path) -> None:
    assert check_output(tmp_path / "A.PNG") == ".png"
    with pytest.raises(RenderError, match="does not exist"):
        check_output(tmp_path / "nowhere" / "a.png")


def test_an_instance_cannot_be_animated(swap: Instance, tmp_path: Path) -> None:
    with pytest.raises(RenderError, match="cannot animate an instance"):
        render_to_file(swap, tmp_path / "a.gif")


def test_accepts_a_file_name_and_writes_png_pdf(tmp_path: Path) -> None:
    png = render_to_file(str(examples.path("swap-and-shift", "plan")), tmp_path / "p.png")
    with Image.open(png) as im:
        assert im.size == (800, still_figure(examples.load("swap-and-shift")).bbox.height + 30)
    pdf = render_to_file(examples.load("l-with-post"), tmp_path / "l.pdf")
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF") and b"/Type /Page" in data and len(data) > 2000


def test_width_and_aspect(lroom: Instance, tmp_path: Path) -> None:
    out = render_to_file(lroom, tmp_path / "l.png", width_px=300)
    with Image.open(out) as im:
        w, h = im.size
    assert w == 300 and h > w  # the L is square; the title band makes it taller


def test_a_plan_without_moves_still_renders(swap_plan: Plan, tmp_path: Path) -> None:
    data = swap_plan.to_json_dict()
    data["moves"], data["status"] = [], "timeout"
    empty = parse_plan(data)
    render_to_file(empty, tmp_path / "empty.png")
    render_to_file(empty, tmp_path / "empty.gif", fps=5)
    with Image.open(tmp_path / "empty.gif") as im:
        assert im.n_frames == 2  # the start and end holds


def test_plan_over_regions_shows_faces_through_the_discs(swap_plan: Plan) -> None:
    from matplotlib.patches import Circle, PathPatch

    from rearrange.viz.style import REGION_DISC_ALPHA

    fig = still_figure(swap_plan, regions=True)
    ax, cbar = fig.axes
    discs = [
        p for p in ax.patches if isinstance(p, Circle) and str(p.get_gid()).startswith("start")
    ]
    faces = [
        p for p in ax.patches if isinstance(p, PathPatch) and str(p.get_gid()).startswith("face")
    ]
    assert len(discs) == 3 and all(d.get_alpha() == REGION_DISC_ALPHA for d in discs)
    assert len(faces) > 9  # the plan's buffer at (3, 6.5) is a pose too: more faces
    assert [t.get_text() for t in cbar.get_yticklabels()][:3] == ["0", "1", "2"]
