"""``shade --workers N``: a frame that fails, or workers that die, is one line naming the
frames, as the local run says it (issue 18, section 3: it was a 48-line Dask log and
traceback, or ``FutureCancelledError ... already forgotten``)."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner

from tonekit.cli import cli

pytestmark = [pytest.mark.gl, pytest.mark.slow]
distributed = pytest.importorskip("dask.distributed")


def run(*args):
    return CliRunner().invoke(cli, [*map(str, args)])


def make_shot(folder, n, size="48x32", model="builtin:torus"):
    folder.mkdir()
    for k in range(1, n + 1):
        a = 2 * math.pi * k / n
        eye = f"{2.6 * math.sin(a):.4f},1.2,{2.6 * math.cos(a):.4f}"
        res = run("render", model, "--size", size, "--samples", "1", "--eye", eye,
                  "-o", folder.parent / "b.png", "--aov", folder / f"p.{k:04d}.exr")  # fmt: skip
        assert res.exit_code == 0, res.output
    return folder


def test_a_corrupt_frame_on_workers_is_one_line_naming_it(tmp_path, capfd):
    shot = make_shot(tmp_path / "shot", 4)
    (shot / "p.0002.exr").write_bytes(b"not an exr")
    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.run(
        [sys.executable, "-m", "tonekit", "shade", str(shot / "p.####.exr"), "-o",
         str(out / "f.####.png"), "--workers", "2", "-q"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    text = (proc.stdout + proc.stderr).strip()
    assert proc.returncode == 1, text
    assert len(text.splitlines()) == 1, text
    assert text.startswith("Error: ") and "p.0002.exr" in text and "Traceback" not in text
    assert "distributed" not in text and "Compute Failed" not in text
    local = run("shade", shot / "p.####.exr", "-o", out / "g.####.png")
    assert local.exit_code == 1
    # the same words as the local run (which stops at the bad frame)
    assert text.removeprefix("Error: ") in local.output
    assert not list(out.glob(".*"))  # no temporary files


def _worker_processes(parent):
    import psutil

    found = []
    for k in parent.children():
        try:
            if "--multiprocessing-fork" in k.cmdline():
                found.append(k)
        except psutil.NoSuchProcess:
            continue
    return found


def test_workers_killed_mid_run_is_one_line_naming_the_frames(tmp_path):
    """Kill every worker process (SIGKILL) again and again once it has started shading;
    however Dask then gives up, the run ends in one line naming frames not shaded.

    "Started shading" is measured, not guessed: a worker's age when the first frame is
    written (a fixed age was too long on a quiet machine, where all the frames were
    shaded before any worker was that old). Restarted workers are killed at that age."""
    import psutil

    shot = make_shot(tmp_path / "shot", 24, size="256x256", model="builtin:bunny")
    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.Popen(
        [sys.executable, "-m", "tonekit", "shade", str(shot / "p.####.exr"), "-o",
         str(out / "f.####.png"), "--workers", "2", "--generator", "hatching", "-q"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    parent = psutil.Process(proc.pid)
    kills, start = 0, time.monotonic()
    shading_age = None  # a worker's age when the first frame came out
    try:
        while proc.poll() is None and time.monotonic() - start < 240:
            for worker in _worker_processes(parent):
                try:
                    age = time.time() - worker.create_time()
                    if shading_age is None and any(out.glob("f.*.png")):
                        shading_age = age
                    if shading_age is not None and age >= shading_age:
                        worker.send_signal(signal.SIGKILL)
                        kills += 1
                except psutil.NoSuchProcess:
                    continue
            time.sleep(0.05)
        text, _ = proc.communicate(timeout=120)
    finally:
        proc.kill()
    text = text.strip()
    assert kills >= 2
    assert proc.returncode == 1, text
    assert len(text.splitlines()) == 1, text
    assert text.startswith("Error: ") and "Traceback" not in text
    assert "p.00" in text and "not shaded" in text, text
    assert "forgotten" not in text
