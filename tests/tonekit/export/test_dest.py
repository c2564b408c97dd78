"""Where an export is written: nothing lost (inputs, a user's files), nothing left (temps).

Issue 18, section 2: an input inside the output folder is refused before any work; a
re-export over an earlier export keeps every file tonekit did not write; a SIGTERM during
an export leaves no temporary folder; export folders get the umask's mode.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

import tonekit.export as tk_export
from tonekit.cli import cli
from tonekit.errors import OutputError
from tonekit.export import export_look

REPO = Path(__file__).parents[3]


def run(*args):
    return CliRunner().invoke(cli, [*map(str, args)])


def hidden(folder: Path) -> list[str]:
    return sorted(n for n in os.listdir(folder) if n.startswith("."))


def tree(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


@pytest.fixture
def e3(tmp_path):
    """An earlier glsl export of a sphere in ``tmp_path/e3``."""
    res = run("export", "builtin:sphere", "--target", "glsl", "-o", tmp_path / "e3",
              "--size", "32x32", "-q")  # fmt: skip
    assert res.exit_code == 0, res.output
    return tmp_path / "e3"


def test_input_inside_the_output_folder_is_refused_before_any_work(e3, monkeypatch):
    before = tree(e3)

    def no_work(*a, **k):  # the model must not even be loaded
        raise AssertionError("the model was loaded before the output was checked")

    monkeypatch.setattr("tonekit.scene.load_scene", no_work)
    res = run("export", e3 / "model.glb", "--target", "glsl", "-o", e3, "--size", "32x32")
    assert res.exit_code == 1, res.output
    assert res.output.startswith("Error: MODEL: ") and "is inside the output folder" in res.output
    assert len(res.output.strip().splitlines()) == 1
    assert tree(e3) == before and not hidden(e3.parent)


def test_input_inside_the_output_folder_is_refused_by_the_library(e3, tmp_path):
    preset = e3 / "mine.toml"
    preset.write_text('[preset]\nsummary = "x"\n[texture]\ngenerator = "cel"\n')
    before = tree(e3)
    with pytest.raises(OutputError, match=r"preset: .*mine.toml' is inside the output folder"):
        export_look(e3, target="glsl", preset=str(preset), size=(16, 16))
    # and through another spelling of the same folder
    other = tmp_path / "sub" / ".." / "e3"
    (tmp_path / "sub").mkdir()
    with pytest.raises(OutputError, match="is inside the output folder"):
        export_look(other, target="glsl", model=str(e3 / "model.glb"), size=(16, 16))
    assert tree(e3) == before


def test_check_export_dest_names_the_option():
    with pytest.raises(OutputError, match=r"^--texture: '.*/out/t.png' is inside the output"):
        tk_export.check_export_dest(
            "/tmp/out", inputs={"--texture": "/tmp/out/t.png", "MODEL": None}
        )
    tk_export.check_export_dest(
        "/tmp/out", inputs={"MODEL": "builtin:sphere", "--texture": "/tmp/o/t.png"}
    )


def test_re_export_keeps_the_users_files(e3):
    (e3 / "notes.txt").write_text("my notes")
    (e3 / "glsl" / "mine.frag").write_text("// my shader")
    (e3 / "refs").mkdir()
    (e3 / "refs" / "ref.png").write_bytes(b"png")
    res = run("export", "builtin:torus", "--target", "threejs", "-o", e3, "--size", "32x32", "-q")
    assert res.exit_code == 0, res.output
    assert (e3 / "notes.txt").read_text() == "my notes"
    assert (e3 / "glsl" / "mine.frag").read_text() == "// my shader"
    assert (e3 / "refs" / "ref.png").read_bytes() == b"png"
    assert (e3 / "index.html").is_file()  # the new export is there
    # what the earlier (glsl) export wrote and the new one does not is gone
    assert not (e3 / "glsl" / "330").exists()
    assert not hidden(e3.parent)


def test_re_export_refuses_to_replace_a_users_file_by_its_own(e3):
    (e3 / "index.html").write_text("<p>my page</p>")  # the threejs export writes index.html
    before = tree(e3)
    res = run("export", "builtin:torus", "--target", "threejs", "-o", e3, "--size", "32x32")
    assert res.exit_code == 1 and "index.html" in res.output, res.output
    assert "did not write" in res.output
    assert tree(e3) == before and not hidden(e3.parent)


def test_export_folder_mode_follows_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        out = export_look(tmp_path / "m", target="glsl", size=(16, 16))
    finally:
        os.umask(old)
    assert (out.stat().st_mode & 0o777) == 0o755
    assert ((out / "look.json").stat().st_mode & 0o777) == 0o644
    os.umask(0o077)
    try:
        out = export_look(tmp_path / "p", target="glsl", size=(16, 16))
    finally:
        os.umask(old)
    assert (out.stat().st_mode & 0o777) == 0o700


# ------------------------------------------------------------------ real signals
SLOW_WRITER = r"""
import sys, time
from tonekit.outputs import install_signal_cleanup
import tonekit.export as export
from tonekit.export import glsl

install_signal_cleanup()
real = glsl.write_glsl

def slow(scene, folder, **kw):
    real(scene, folder, **kw)
    print("writing", flush=True)
    time.sleep(60)

glsl.write_glsl = slow
export.export_look(sys.argv[1], target="glsl", size=(16, 16))
"""

SLOW_SWAP = r"""
import os, signal, sys, time
from tonekit.outputs import install_signal_cleanup
import tonekit.export as export

install_signal_cleanup()
real = export._swap_in

def swap(*args, **kw):
    # The signal arrives in the middle of replacing the folder: it must wait for the end.
    os.kill(os.getpid(), int(sys.argv[2]))
    time.sleep(0.2)
    return real(*args, **kw)

export._swap_in = swap
export.export_look(sys.argv[1], target="glsl", size=(16, 16))
print("not reached", flush=True)
"""


@pytest.mark.parametrize("signame", ["SIGTERM", "SIGHUP", "SIGINT"])
def test_signal_while_writing_leaves_no_temporary_folder(tmp_path, e3, signame):
    sig = getattr(signal, signame)
    (e3 / "notes.txt").write_text("my notes")
    before = tree(e3)
    proc = subprocess.Popen([sys.executable, "-c", SLOW_WRITER, str(e3)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        assert proc.stdout.readline() == "writing\n", proc.stderr.read()
        assert hidden(tmp_path)  # the temporary folder, being written
        proc.send_signal(sig)
        rc = proc.wait(timeout=30)
    finally:
        proc.kill()
    assert rc == (128 + sig if sig != signal.SIGINT else -sig), proc.stderr.read()
    assert hidden(tmp_path) == [] and tree(e3) == before


@pytest.mark.parametrize("signame", ["SIGTERM", "SIGINT"])
def test_signal_during_the_swap_waits_for_it(tmp_path, e3, signame):
    sig = getattr(signal, signame)
    (e3 / "notes.txt").write_text("my notes")
    proc = subprocess.run([sys.executable, "-c", SLOW_SWAP, str(e3), str(int(sig))],
                          capture_output=True, text=True, timeout=60)  # fmt: skip
    assert proc.returncode == (128 + sig if sig != signal.SIGINT else -sig), proc.stderr
    assert "not reached" not in proc.stdout
    # the swap finished: the new export is whole, the user's notes are kept, nothing is left
    assert (e3 / "look.json").is_file() and (e3 / "notes.txt").read_text() == "my notes"
    assert hidden(tmp_path) == []


def test_sigterm_at_any_moment_of_a_cli_export_leaves_nothing(tmp_path, e3):
    """The issue's trial: SIGTERM to ``tonekit export`` at moments spread over its writing."""
    (e3 / "notes.txt").write_text("my notes")
    tonekit = [sys.executable, "-m", "tonekit"]
    args = ["export", "builtin:bunny", "--target", "glsl", "-o", str(e3), "--generator",
            "noise", "--texture-size", "1024x1024", "-q"]  # fmt: skip
    seen_tmp = 0
    for delay in (0.0, 0.02, 0.08):
        proc = subprocess.Popen([*tonekit, *args], cwd=tmp_path, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 60
        while not hidden(tmp_path) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.001)
        seen_tmp += bool(hidden(tmp_path))
        time.sleep(delay)
        proc.send_signal(signal.SIGTERM)
        rc = proc.wait(timeout=60)
        assert rc in (0, 128 + signal.SIGTERM), proc.stderr.read()
        assert hidden(tmp_path) == []
        assert (e3 / "look.json").is_file() and (e3 / "notes.txt").read_text() == "my notes"
    assert seen_tmp >= 2  # the signals did land while the export was being written


def test_temp_folder_of_a_killed_export_is_removed_by_the_next_one(tmp_path, e3):
    """A SIGKILL cannot be caught: the next export into the same folder removes the leftover."""
    script = textwrap.dedent(SLOW_WRITER)
    proc = subprocess.Popen([sys.executable, "-c", script, str(e3)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        assert proc.stdout.readline() == "writing\n", proc.stderr.read()
        proc.kill()
        proc.wait(timeout=30)
    finally:
        proc.kill()
    assert len(hidden(tmp_path)) == 1
    export_look(e3, target="glsl", size=(16, 16))
    assert hidden(tmp_path) == []
