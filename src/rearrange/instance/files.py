"""Instance and plan files: reading JSON text safely, writing files without losing data.

Reading refuses, with a one-line :class:`~rearrange.instance.values.InstanceError`, what
would otherwise be a traceback or a hang: a file that is not UTF-8, nesting deeper than
``MAX_JSON_DEPTH``, integers longer than ``MAX_INTEGER_DIGITS`` digits, NaN and infinity.
Writing goes through a temporary file in the same folder, and :func:`check_writable` finds an
unwritable destination before long work.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rearrange.instance.values import MAX_INTEGER_DIGITS, MAX_JSON_DEPTH, InstanceError


def decode_json(text: str, source: str) -> Any:
    """Decode JSON text, rejecting ``NaN``/``Infinity``; errors name ``source``.

    Also refused, with one line rather than a ``RecursionError`` or a slow conversion: lists
    and objects nested more than ``MAX_JSON_DEPTH`` levels, and integer literals longer than
    ``MAX_INTEGER_DIGITS`` digits.
    """
    depth = nesting_depth(text)
    if depth > MAX_JSON_DEPTH:
        raise InstanceError(
            f"{source}: lists and objects are nested {depth} levels deep; "
            f"at most {MAX_JSON_DEPTH} are supported"
        )
    try:
        return json.loads(text, parse_constant=_reject_constant, parse_int=_parse_int)
    except json.JSONDecodeError as err:
        raise InstanceError(f"{source} is not valid JSON: {err}") from None
    except RecursionError:  # pragma: no cover - nesting_depth refuses these first
        raise InstanceError(f"{source}: lists and objects are nested too deeply") from None
    except ValueError as err:
        raise InstanceError(f"{source}: {err}") from None


_JSON_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')


def nesting_depth(text: str, chunk: int = 1 << 22) -> int:
    """How deep the lists and objects of JSON ``text`` nest, without parsing it.

    Brackets inside strings do not count.  Runs in chunks with numpy, so a file of millions
    of points costs a fraction of its parse time and little memory.
    """
    skeleton = np.frombuffer(_JSON_STRING.sub("", text).encode("utf-8", "replace"), dtype=np.uint8)
    deepest = level = 0
    for lo in range(0, len(skeleton), chunk):
        c = skeleton[lo : lo + chunk]
        step = (
            (c == ord("[")).astype(np.int32) + (c == ord("{")) - (c == ord("]")) - (c == ord("}"))
        )
        run = np.cumsum(step) + level
        deepest = max(deepest, int(run.max()))
        level = int(run[-1])
    return deepest


def _parse_int(literal: str) -> int:
    if len(literal.lstrip("-")) > MAX_INTEGER_DIGITS:
        raise ValueError(
            f"an integer has {len(literal.lstrip('-'))} digits; "
            f"at most {MAX_INTEGER_DIGITS} are supported"
        )
    return int(literal)


def read_text(path: str | Path) -> str:
    """A file's text; an unreadable file raises :class:`InstanceError` naming it."""
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise InstanceError(f"cannot read {p}: it is not UTF-8 text") from None
    except OSError as err:
        raise InstanceError(f"cannot read {p}: {err.strerror or err}") from None


class OutputError(InstanceError):
    """A file cannot be written where asked; the message says why (one line)."""


def check_writable(path: str | Path, inputs: Sequence[str | Path] = ()) -> Path:
    """``path`` if a file can be written there, else :class:`OutputError` saying why.

    Checked before long work (a solve, a render) so that the work is not lost: the folder
    must exist and take a new file (tried by creating and removing one), ``path`` must not be
    a folder, and it must not be one of the ``inputs`` (which writing would destroy).
    """
    p = Path(path)
    if p.is_dir():
        raise OutputError(f"cannot write {p}: it is a directory")
    parent = p.parent
    if not parent.exists():
        raise OutputError(f"cannot write {p}: directory {parent} does not exist")
    if not parent.is_dir():
        raise OutputError(f"cannot write {p}: {parent} is not a directory")
    for source in inputs:
        if _same_file(p, Path(source)):
            raise OutputError(f"cannot write {p}: it is the input file; choose another name")
    if p.exists() and not os.access(p, os.W_OK):
        raise OutputError(f"cannot write {p}: permission denied")
    try:
        fd, probe = tempfile.mkstemp(dir=parent, prefix=f".{p.name}.", suffix=".probe")
    except OSError as err:
        raise OutputError(f"cannot write {p}: {err.strerror or err}") from None
    os.close(fd)
    os.unlink(probe)
    return p


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and a.samefile(b))
    except OSError:
        return False


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder.

    A failure (a full disk, say) leaves the old file as it was and no temporary file behind;
    raises :class:`OutputError` naming the file.
    """
    p = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".part")
    except OSError as err:
        raise OutputError(f"cannot write {p}: {err.strerror or err}") from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fp:
            fp.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, p)
    except OSError as err:
        raise OutputError(f"cannot write {p}: {err.strerror or err}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a finite number (NaN and infinity are not allowed)")
