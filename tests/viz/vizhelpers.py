"""Pixel helpers for the picture tests (a uniquely named module, so that imports never pick
up another directory's ``conftest``)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
from PIL import Image


def read_rgb(path: Path, frame: int = 0) -> np.ndarray:
    """The RGB pixels of an image file (of one frame of a GIF)."""
    with Image.open(path) as im:
        im.seek(frame)
        return np.asarray(im.convert("RGB"))


def rgb255(color: tuple[float, ...]) -> np.ndarray:
    return np.round(np.asarray(color[:3]) * 255).astype(int)


def dominant(img: np.ndarray, col: int, row: int, r_in: float, r_out: float) -> np.ndarray:
    """The most common colour in the annulus ``r_in..r_out`` pixels around (col, row)."""
    h, w = img.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w]
    d = np.hypot(xx - col, yy - row)
    sel = img[(d >= r_in) & (d <= r_out)]
    (best, _), *_ = Counter(map(tuple, sel.tolist())).most_common(1)
    return np.asarray(best)


def close(a: np.ndarray, b: np.ndarray, tol: int = 3) -> bool:
    return bool(np.abs(np.asarray(a, int) - np.asarray(b, int)).max() <= tol)
