"""The log pump: output kept up to the cap, then a cut line and the output's last bytes."""

from __future__ import annotations

import os

from rearrange.bench.logs import LogPump


def pump_through(tmp_path, data: bytes, limit: int) -> tuple[LogPump, bytes]:
    r, w = os.pipe()
    pump = LogPump(r, tmp_path / "run.log", limit)
    for i in range(0, len(data), 4096):
        os.write(w, data[i : i + 4096])
    os.close(w)
    pump.close()
    path = tmp_path / "run.log"
    return pump, path.read_bytes() if path.exists() else b""


def test_output_under_the_cap_is_kept_whole(tmp_path):
    pump, text = pump_through(tmp_path, b"hello\n" * 100, 10_000)
    assert text == b"hello\n" * 100 and pump.cut_bytes == 0


def test_output_over_the_cap_keeps_its_start_and_end(tmp_path):
    data = b"".join(b"line %d\n" % i for i in range(100_000))
    pump, text = pump_through(tmp_path, data, 20_000)
    head, _, rest = text.partition(b"\n[log cut: ")
    assert data.startswith(head) and len(head) == 10_000
    assert data.endswith(rest.partition(b"]\n")[2])
    assert pump.cut_bytes == len(data) - 20_000
    assert len(text) < 20_200


def test_no_output_makes_no_file(tmp_path):
    _pump, text = pump_through(tmp_path, b"", 100)
    assert text == b"" and not (tmp_path / "run.log").exists()


def test_an_unwritable_log_still_drains_the_pipe(tmp_path):
    r, w = os.pipe()
    pump = LogPump(r, tmp_path / "gone" / "run.log", 100)
    for _ in range(64):  # more than a pipe holds: a stuck pump would block this write
        os.write(w, b"x" * 4096)
    os.close(w)
    pump.close()
    assert not (tmp_path / "gone").exists()
