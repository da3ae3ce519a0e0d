"""`rearrange render`: instance or plan by its format, the suffix picks the kind, exit 2."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import one_line_error, run
from PIL import Image

from rearrange import examples
from rearrange.viz import object_colors, plan_timeline, still_figure
from rearrange.viz.layout import data_to_pixel
from rearrange.viz.source import load_source

PLAN = str(examples.path("swap-and-shift", "plan"))
INSTANCE = str(examples.path("swap-and-shift"))


def test_instance_png_has_the_start_colours(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "i.png"
    code, stdout, err = run(capsys, "render", INSTANCE, "-o", str(out))
    assert (code, err) == (0, "") and str(out) in stdout
    img = np.asarray(Image.open(out).convert("RGB"))
    inst = examples.load("swap-and-shift")
    ax = still_figure(inst).axes[0]
    for i, (x, y) in enumerate(inst.starts):
        c, r = data_to_pixel(ax, x + 0.6 * inst.radius, y)  # beside the number
        want = np.round(np.asarray(object_colors(3)[i][:3]) * 255)
        assert np.abs(img[r, c] - want).max() <= 2, i


def test_plan_svg_has_an_element_per_disc(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "p.svg"
    code, _, err = run(capsys, "render", PLAN, "-o", str(out))
    assert (code, err) == (0, "")
    text = out.read_text()
    assert len(re.findall(r'id="start-\d+"', text)) == 3
    assert len(re.findall(r'id="move-\d+"', text)) == 4


def test_plan_gif_follows_fps_and_duration(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "p.gif"
    args = ["render", PLAN, "-o", str(out), "--fps", "5", "--duration", "3", "--width", "256"]
    code, _, err = run(capsys, *args)
    assert (code, err) == (0, "")
    t = plan_timeline(load_source(PLAN), fps=5, duration=3.0)  # type: ignore[arg-type]
    with Image.open(out) as im:
        assert im.n_frames == t.gif_frames
        assert im.size[0] == 256
        total = 0
        for i in range(im.n_frames):
            im.seek(i)
            total += im.info["duration"]
    assert total == 3000


@pytest.mark.parametrize(
    ("args", "parts"),
    [
        (["-o", "{tmp}/x.jpg"], ["'.jpg' is not a picture type", ".png, .svg, .pdf, .gif or .mp4"]),
        (["-o", "{tmp}/x"], ["no suffix"]),
        (["-o", "{tmp}/x.gif", "--fps", "0"], ["--fps must be between 1 and 1000, got 0"]),
        (["-o", "{tmp}/x.gif", "--duration", "-1"], ["--duration must be a positive"]),
        (["-o", "{tmp}/x.gif", "--fps", "60"], ["too fast for a GIF"]),
        (["-o", "{tmp}/no/x.png"], ["does not exist"]),
        (["-o", "{tmp}/x.png", "--width", "10"], ["--width must be between"]),
    ],
)
def test_bad_requests_exit_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], parts: list[str]
) -> None:
    code, _, err = run(capsys, "render", PLAN, *[a.format(tmp=tmp_path) for a in args])
    assert code == 2
    one_line_error(err, *parts)
    assert not [p for p in tmp_path.rglob("x*")]


def test_bad_files_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "render", str(tmp_path / "none.json"), "-o", str(tmp_path / "a.png"))
    assert code == 2
    one_line_error(err, "cannot read")
    movie = tmp_path / "m.json"
    movie.write_text('{"format": "rearrangement-movie/1"}')
    code, _, err = run(capsys, "render", str(movie), "-o", str(tmp_path / "a.png"))
    assert code == 2
    one_line_error(err, "unknown format 'rearrangement-movie/1'")
    code, _, err = run(capsys, "render", INSTANCE, "-o", str(tmp_path / "a.mp4"))
    assert code == 2
    one_line_error(err, "cannot animate an instance")


def test_console_script_renders_regions(tmp_path: Path) -> None:
    exe = Path(sys.executable).parent / "rearrange"
    out = tmp_path / "r.png"
    proc = subprocess.run(
        [str(exe), "render", INSTANCE, "-o", str(out), "--regions"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    with Image.open(out) as im:
        assert im.size[0] == 800
    bad = subprocess.run(
        [str(exe), "render", INSTANCE, "-o", str(tmp_path / "r.bmp")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr


# -------------------------------------------------- issue 11: frame caps and no .part files
@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["-o", "{tmp}/a.gif", "--duration", "1e9", "--fps", "1"], "at most 20000 are supported"),
        (["-o", "{tmp}/a.mp4", "--fps", "1000000"], "--fps must be between 1 and 1000"),
        (["-o", "{tmp}/a.mp4", "--fps", "1000", "--duration", "60"], "60000 frames"),
    ],
)
def test_frame_caps_are_clear_errors_and_leave_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], expected: str
) -> None:
    code, _, err = run(capsys, "render", PLAN, *[a.format(tmp=tmp_path) for a in args])
    assert code == 2
    one_line_error(err, expected)
    assert list(tmp_path.iterdir()) == []


def test_a_failed_still_leaves_no_part_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from matplotlib.figure import Figure

    def full_disk(self: Figure, fname: object, **kwargs: object) -> None:
        Path(str(fname)).write_bytes(b"half a picture")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", full_disk)
    code, _, err = run(capsys, "render", PLAN, "-o", str(tmp_path / "a.png"))
    assert code == 2
    one_line_error(err, "No space left on device")
    assert list(tmp_path.iterdir()) == []


def test_sigterm_while_animating_leaves_no_part_file(tmp_path: Path) -> None:
    import signal
    import time

    out = tmp_path / "long.mp4"
    proc = subprocess.Popen(
        [sys.executable, "-m", "rearrange", "render", PLAN, "-o", str(out), "--duration", "600",
         "--fps", "30", "--width", "320"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        for _ in range(1200):  # wait (up to 2 minutes) until the animation is being written
            if list(tmp_path.glob("*.part*")) or proc.poll() is not None:
                break
            time.sleep(0.1)
        assert list(tmp_path.glob("*.part*")), "the animation never started"
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130
    one_line_error(err, "interrupted: ", "long.mp4 was not written")
    assert list(tmp_path.iterdir()) == []
