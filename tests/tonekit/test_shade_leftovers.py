"""A ``shade`` sequence killed outright (SIGKILL) leaves a temp of the frame it was writing;
``--skip-existing`` and the next run remove that leftover of their own output at once (not
after the 300 s that a temp of another output must wait)."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys

import pytest
from click.testing import CliRunner

from tonekit.cli import cli
from tonekit.io._atomic import STALE_AFTER_S, is_temp_name

pytestmark = pytest.mark.gl


def run(*args):
    return CliRunner().invoke(cli, [*map(str, args)])


# The CLI, with the image writer stuck after the frame's temp exists: what a SIGKILL mid-write
# leaves (an empty temp of our naming).
STUCK = r"""
import sys, time
import tonekit.io as io

real = io.write_image
def stuck(path, *a, **k):
    if "0002" in str(path):
        print("writing", flush=True)
        time.sleep(120)
    return real(path, *a, **k)
io.write_image = stuck
from tonekit.cli import main
main(sys.argv[1:])
"""


@pytest.fixture
def shot(tmp_path):
    folder = tmp_path / "shot"
    folder.mkdir()
    for k in (1, 2, 3):
        a = 2 * math.pi * k / 3
        eye = f"{2.6 * math.sin(a):.4f},1.2,{2.6 * math.cos(a):.4f}"
        res = run("render", "builtin:torus", "--size", "32x24", "--samples", "1", "--eye", eye,
                  "-o", tmp_path / "b.png", "--aov", folder / f"p.{k:04d}.exr")  # fmt: skip
        assert res.exit_code == 0, res.output
    return folder


def _kill_mid_frame_2(shot, out):
    args = ["shade", str(shot / "p.####.exr"), "-o", str(out / "f.####.png"), "-q"]
    proc = subprocess.Popen([sys.executable, "-c", STUCK, *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        assert proc.stdout.readline() == "writing\n", proc.stderr.read()
        proc.send_signal(signal.SIGKILL)
        assert proc.wait(timeout=30) == -signal.SIGKILL
    finally:
        proc.kill()
    left = [n for n in os.listdir(out) if is_temp_name(n)]
    assert len(left) == 1 and left[0].startswith(".f.0002.tonekit-"), os.listdir(out)
    assert (out / left[0]).stat().st_size == 0  # young: far from STALE_AFTER_S
    return left[0]


@pytest.mark.parametrize("existed", [False, True], ids=["new-frame", "rewritten-frame"])
def test_skip_existing_cleans_up_its_own_leftover_at_once(tmp_path, shot, existed):
    out = tmp_path / "out"
    out.mkdir()
    if existed:  # a first run wrote every frame; the killed one was writing frame 2 again
        assert run("shade", shot / "p.####.exr", "-o", out / "f.####.png").exit_code == 0
    _kill_mid_frame_2(shot, out)
    res = run("shade", shot / "p.####.exr", "-o", out / "f.####.png", "--skip-existing")
    assert res.exit_code == 0, res.output
    assert sorted(os.listdir(out)) == ["f.0001.png", "f.0002.png", "f.0003.png"]


def test_the_next_run_cleans_up_its_own_leftover_at_once(tmp_path, shot):
    out = tmp_path / "out"
    out.mkdir()
    _kill_mid_frame_2(shot, out)
    assert STALE_AFTER_S >= 60  # what a temp of another output still waits for
    res = run("shade", shot / "p.####.exr", "-o", out / "f.####.png")
    assert res.exit_code == 0, res.output
    assert sorted(os.listdir(out)) == ["f.0001.png", "f.0002.png", "f.0003.png"]


def test_a_young_leftover_of_another_output_is_kept(tmp_path, shot):
    out = tmp_path / "out"
    out.mkdir()
    left = _kill_mid_frame_2(shot, out)
    res = run("shade", shot / "p.0001.exr", "-o", out / "g.png")  # not f.0002.png
    assert res.exit_code == 0, res.output
    assert left in os.listdir(out)  # could be a live writer's on another machine: the age rule
