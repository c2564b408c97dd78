"""``python -m tonekit`` from a folder that holds a ``tonekit`` folder (issue 18, section 4).

``python -m`` puts the working directory first on ``sys.path``, where the folder is a
namespace package; an editable install's meta-path finder comes after it, so the command
failed with ``ImportError: cannot import name '__version__' from 'tonekit' (unknown
location)``. Checked in a subprocess for the editable install of this checkout and for the
layout of a regular install (the package copied as ``setup.py`` maps it).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def shadowed(tmp_path):
    """A working folder holding an unrelated ``tonekit`` folder (no __init__.py)."""
    work = tmp_path / "work"
    (work / "tonekit").mkdir(parents=True)
    (work / "tonekit" / "notes.txt").write_text("not a package")
    return work


def run_m(cwd, *args, env=None):
    return subprocess.run([sys.executable, "-m", "tonekit", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)  # fmt: skip


def test_editable_install(shadowed):
    import tonekit

    assert "site-packages" not in tonekit.__file__  # this checkout, through the finder
    done = run_m(shadowed, "--version")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"tonekit, version {tonekit.__version__}"
    done = run_m(shadowed, "texture", "list", "--json")  # a mapped subpackage (generators)
    assert done.returncode == 0, done.stderr[-2000:]
    assert '"stipple"' in done.stdout


def test_regular_install_layout(shadowed, tmp_path):
    site = tmp_path / "site"
    shutil.copytree(
        ROOT / "tonekit", site / "tonekit", ignore=shutil.ignore_patterns("__pycache__")
    )
    for folder in ("generators", "renderer", "gallery"):  # as setup.py maps them
        shutil.copytree(ROOT / folder, site / "tonekit" / folder,
                        ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    init = site / "tonekit" / "__init__.py"
    text = init.read_text()
    marked = re.sub(r'__version__ = "([^"]+)"', r'__version__ = "\1+regular"', text, count=1)
    assert marked != text
    init.write_text(marked)
    env = {**os.environ, "PYTHONPATH": str(site)}
    done = run_m(shadowed, "--version", env=env)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith("+regular")  # the copy, not the checkout
    done = run_m(shadowed, "render", "builtin:sphere", "-o", "s.png", "--size", "16x16", env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    assert (shadowed / "s.png").is_file()


def test_the_issues_reproduction(shadowed):
    done = run_m(shadowed, "--version")
    assert "ImportError" not in done.stderr and done.returncode == 0
