"""animate_plan: constant-speed timeline, one frame group per move, GIF and MP4 content."""

from __future__ import annotations

import math
from pathlib import Path

import imageio.v2
import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image
from vizhelpers import close, dominant, read_rgb, rgb255

from rearrange.plan import Plan, parse_plan
from rearrange.viz import AnimationError, animate_plan, object_colors, plan_timeline
from rearrange.viz.animate import (
    CAPTION_PX,
    MAX_DEFAULT_SECONDS,
    SECONDS_PER_WORKSPACE,
    _allocate,
    caption_for,
    render_frames,
)
from rearrange.viz.moves import arrangements, buffer_flags, path_length, path_points, point_along
from rearrange.viz.style import HIGHLIGHT_EDGE

WIDTH = 320
FPS = 10


def test_default_pace_is_constant_speed(swap_plan: Plan) -> None:
    t = plan_timeline(swap_plan, fps=FPS)
    speed = swap_plan.instance.size / SECONDS_PER_WORKSPACE
    lengths = [path_length(path_points(m)) for m in swap_plan.moves]
    assert t.move_frames == tuple(round(L / speed * FPS) for L in lengths) == (8, 5, 6, 11)
    assert t.hold_frames == 6
    assert t.total_frames == 42 and t.gif_frames == 32
    assert len(list(t.frames())) == t.total_frames


def test_duration_fixes_the_length(swap_plan: Plan) -> None:
    t = plan_timeline(swap_plan, fps=20, duration=3.0)
    assert t.total_frames == 60
    assert min(t.move_frames) >= 1
    lengths = [path_length(path_points(m)) for m in swap_plan.moves]
    per_unit = [f / L for f, L in zip(t.move_frames, lengths, strict=True)]
    assert max(per_unit) - min(per_unit) < 2 / min(lengths)  # same speed up to rounding
    tiny = plan_timeline(swap_plan, fps=5, duration=0.1)
    assert tiny.move_frames == (1, 1, 1, 1)  # at least one frame per move


def test_allocate_is_exact_and_proportional() -> None:
    assert _allocate([1.0, 1.0, 2.0], 8) == [2, 2, 4]
    assert sum(_allocate([0.3, 5.0, 0.0], 17)) == 17
    assert _allocate([0.0, 0.0], 4) == [2, 2]
    assert _allocate([1.0, 2.0], 1) == [1, 1]
    assert _allocate([], 5) == []


def test_frames_end_each_move_on_its_path_end(swap_plan: Plan) -> None:
    t = plan_timeline(swap_plan, fps=FPS)
    frames = list(t.frames())
    assert [f.index for f in frames] == list(range(t.total_frames))
    for k, m in enumerate(t.move_frames):
        group = [f for f in frames if f.move == k]
        assert len(group) == m and group[-1].fraction == 1.0
        assert [f.fraction for f in group] == sorted(f.fraction for f in group)


@pytest.mark.parametrize(("fps", "duration"), [(0, None), (2.5, None), (10, 0.0), (10, -1.0)])
def test_bad_pace_is_refused(swap_plan: Plan, fps: object, duration: float | None) -> None:
    with pytest.raises(AnimationError):
        plan_timeline(swap_plan, fps=fps, duration=duration)  # type: ignore[arg-type]


def test_bad_outputs_are_refused(swap_plan: Plan, tmp_path: Path) -> None:
    with pytest.raises(AnimationError, match=r"\.gif or \.mp4"):
        animate_plan(swap_plan, tmp_path / "a.png")
    with pytest.raises(AnimationError, match="too fast for a GIF"):
        animate_plan(swap_plan, tmp_path / "a.gif", fps=60)
    assert not list(tmp_path.iterdir())


def test_captions_name_step_object_and_destination(swap_plan: Plan) -> None:
    t = plan_timeline(swap_plan, fps=FPS)
    flags = buffer_flags(swap_plan)
    caps = [caption_for(swap_plan, f, flags) for f, _ in t.pictures()]
    assert caps[0] == "start: 3 objects, 4 moves"
    assert "step 2 of 4: object 0 to buffer" in caps
    assert "step 4 of 4: object 0 to goal" in caps
    assert caps[-1] == "done: 4 transfers, 1 to a buffer"


def _pixel(img_h: int, img_w: int, plan: Plan, x: float, y: float) -> tuple[int, int]:
    """Data point -> (col, row) in an animation frame (same layout as render_frames)."""
    from rearrange.viz.animate import make_layout

    lay = make_layout(plan.instance, width_px=WIDTH, top_px=CAPTION_PX, multiple=16)
    assert (lay.height_px, lay.width_px) == (img_h, img_w)
    lay.ax.set_xlim(0, 12)
    lay.ax.set_ylim(0, 8)
    lay.ax.set_aspect("equal", adjustable="box")
    lay.ax.apply_aspect()
    px, py = lay.ax.transData.transform((x, y))
    return int(px), int(img_h - py)


def _rim_colour(img: np.ndarray, plan: Plan, x: float, y: float) -> np.ndarray:
    h, w = img.shape[:2]
    c, r = _pixel(h, w, plan, x, y)
    c1, _ = _pixel(h, w, plan, x + plan.instance.radius, y)
    rp = c1 - c
    return dominant(img, c, r, rp - 2.0, rp + 0.5)


def test_gif_has_one_frame_group_per_move(swap_plan: Plan, tmp_path: Path) -> None:
    out = tmp_path / "plan.gif"
    t = animate_plan(swap_plan, out, fps=FPS, width_px=WIDTH)
    with Image.open(out) as im:
        assert im.n_frames == t.gif_frames == 2 + sum(t.move_frames)
        delays = []
        for i in range(im.n_frames):
            im.seek(i)
            delays.append(im.info["duration"])
    assert delays[0] == delays[-1] == t.hold_frames * 1000 // FPS
    assert set(delays[1:-1]) == {1000 // FPS}
    assert sum(delays) == round(1000 * t.seconds)
    cols = [rgb255(c) for c in object_colors(3)]
    dark = rgb255(tuple(int(HIGHLIGHT_EDGE[i : i + 2], 16) / 255 for i in (1, 3, 5)))
    first = 1
    prev_caption = read_rgb(out, 0)[: CAPTION_PX - 10]
    for k, (move, m) in enumerate(zip(swap_plan.moves, t.move_frames, strict=True)):
        group = range(first, first + m)
        captions = [read_rgb(out, i)[: CAPTION_PX - 10] for i in (group[0], group[-1])]
        assert np.array_equal(captions[0], captions[1])  # one caption per move...
        assert not np.array_equal(captions[0], prev_caption)  # ...and a new one each move
        prev_caption = captions[0]
        pts = path_points(move)
        mid = group[len(group) // 2]
        frac = (mid - first + 1) / m
        img = read_rgb(out, mid)
        x, y = point_along(pts, frac)
        assert close(_rim_colour(img, swap_plan, x, y), dark, 40), k  # the mover is highlighted
        for other, (ox, oy) in enumerate(arrangements(swap_plan)[k]):
            if other != move.object:  # the others are not highlighted
                assert not close(_rim_colour(img, swap_plan, ox, oy), dark, 40), (k, other)
        last = read_rgb(out, group[-1])
        h, w = last.shape[:2]
        c, r = _pixel(h, w, swap_plan, *pts[-1])
        c1, _ = _pixel(h, w, swap_plan, pts[-1][0] + 1.0, pts[-1][1])
        assert close(dominant(last, c, r, 0.5 * (c1 - c), 0.8 * (c1 - c)), cols[move.object])
        first += m
    # before move 2 the buffer spot is empty; after it object 0 is parked there
    before = read_rgb(out, t.move_frames[0])  # last frame of move 1
    h, w = before.shape[:2]
    c, r = _pixel(h, w, swap_plan, 3.0, 6.5)
    assert not close(dominant(before, c, r, 6, 10), cols[0], 60)


def test_mp4_opens_with_the_expected_frames(swap_plan: Plan, tmp_path: Path) -> None:
    out = tmp_path / "plan.mp4"
    t = animate_plan(swap_plan, out, fps=FPS, width_px=WIDTH)
    n, secs = imageio_ffmpeg.count_frames_and_secs(str(out))
    assert n == t.total_frames == 42
    assert math.isclose(secs, t.seconds, abs_tol=0.15)
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    w, h = meta["size"]
    assert (w % 16, h % 16) == (0, 0)
    frames = [np.frombuffer(f, np.uint8).reshape(h, w, 3) for f in reader]
    assert len(frames) == n
    cols = [rgb255(c) for c in object_colors(3)]
    end_of_move2 = t.hold_frames + t.move_frames[0] + t.move_frames[1] - 1
    c, r = _pixel(h, w, swap_plan, 3.0, 6.5)
    parked = dominant(frames[end_of_move2], c, r, 6, 10)
    assert close(parked, cols[0], 30)  # object 0 sits on the buffer (lossy video: loose)
    assert not close(dominant(frames[0], c, r, 6, 10), cols[0], 60)
    reader = imageio.v2.get_reader(out)  # and imageio itself opens it
    try:
        assert reader.count_frames() == n and reader.get_meta_data()["fps"] == FPS
        assert np.array_equal(reader.get_data(end_of_move2), frames[end_of_move2])
    finally:
        reader.close()


def test_blitted_frames_equal_full_redraws(swap_plan: Plan) -> None:
    t = plan_timeline(swap_plan, fps=4)
    fast = [a for a, _ in render_frames(swap_plan, t, width_px=WIDTH, blit=True)]
    slow = [a for a, _ in render_frames(swap_plan, t, width_px=WIDTH, blit=False)]
    assert len(fast) == len(slow) == t.gif_frames
    assert all(np.array_equal(a, b) for a, b in zip(fast, slow, strict=True))


def test_long_plans_are_capped_by_default(swap_plan: Plan) -> None:
    data = swap_plan.to_json_dict()
    there, back = data["moves"][0], {"object": 2, "path": data["moves"][0]["path"][::-1]}
    data["moves"] = [there, back] * 40  # 80 moves of length 4 in a 12-wide room
    t = plan_timeline(parse_plan(data), fps=FPS)
    assert t.seconds == MAX_DEFAULT_SECONDS
    assert max(t.move_frames) - min(t.move_frames) <= 1  # still one speed (up to rounding)


def test_gif_delays_add_up_at_awkward_rates(swap_plan: Plan, tmp_path: Path) -> None:
    out = tmp_path / "p.gif"
    t = animate_plan(swap_plan, out, fps=15, duration=2.0, width_px=WIDTH)
    with Image.open(out) as im:
        assert im.n_frames == t.gif_frames
        delays = []
        for i in range(im.n_frames):
            im.seek(i)
            delays.append(im.info["duration"])
    assert sum(delays) == 2000 and set(delays[1:-1]) <= {60, 70}
    assert [p.name for p in tmp_path.iterdir()] == ["p.gif"]  # no temporary left behind


# ------------------------------------------------------------- issue 11: frame budget caps
@pytest.mark.parametrize(
    ("fps", "duration", "expected"),
    [
        (1, 1e9, "1e+09 s at 1 fps is 1000000000 frames; at most 20000 are supported"),
        (1_000_000, None, "fps 1000000 is too fast: at most 1000 frames per second"),
        (1000, 21.0, "21 s at 1000 fps is 21000 frames"),
        (1000, None, "30 s at 1000 fps is 30000 frames"),
    ],
)
def test_frame_budget_is_capped(
    swap_plan: Plan, fps: int, duration: float | None, expected: str
) -> None:
    if duration is None and fps == 1000:  # a long plan at the default pace: 30 s of frames
        swap_plan = swap_plan.model_copy(update={"moves": swap_plan.moves * 40})
    with pytest.raises(AnimationError, match=expected.replace("+", r"\+")):
        plan_timeline(swap_plan, fps, duration)


def test_too_many_moves_to_animate(swap_plan: Plan) -> None:
    many = swap_plan.model_copy(update={"moves": swap_plan.moves * 5000})
    with pytest.raises(AnimationError, match="the plan has 20000 moves, too many to animate"):
        plan_timeline(many, 20)


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_a_failure_while_writing_leaves_no_part_file(
    swap_plan: Plan, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, suffix: str
) -> None:
    from rearrange.viz import animate

    real = animate.render_frames

    def failing(*args: object, **kwargs: object):  # type: ignore[no-untyped-def]
        frames = real(*args, **kwargs)  # type: ignore[arg-type]
        yield next(frames)
        yield next(frames)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(animate, "render_frames", failing)
    with pytest.raises(OSError, match="No space left"):
        animate_plan(swap_plan, tmp_path / f"a{suffix}", width_px=160)
    assert list(tmp_path.iterdir()) == []
