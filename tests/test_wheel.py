"""A built wheel installs ``tonekit`` and nothing else at the top level, is typed, carries
every data file of its packages, and works from where it is installed.

The wheel is built (``pip wheel --no-deps``) from a copy of the working tree, so the build
leaves nothing in it; then unpacked into a folder that a fresh interpreter imports from
(the dependencies come from this environment), outside the source tree.
"""

from __future__ import annotations

import fnmatch
import os
import shutil
import subprocess
import sys
import textwrap
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


def _tree_files() -> list[str]:
    """The working tree's files as git sees them (tracked, and new ones not ignored)."""
    out = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return [f for f in out.splitlines() if (ROOT / f).is_file()]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    src = tmp_path_factory.mktemp("src")
    for rel in _tree_files():
        (src / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / rel, src / rel)
    out = tmp_path_factory.mktemp("dist")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(src)],
        check=True,
        capture_output=True,
    )
    [built] = out.glob("tonekit-*.whl")
    return built


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory) -> Path:
    site = tmp_path_factory.mktemp("site")
    with zipfile.ZipFile(wheel) as z:
        z.extractall(site)
    return site


def _install_path(rel: str, mapped: dict[str, str]) -> str:
    """Where a repository file lands in the wheel (``renderer/x`` -> ``tonekit/renderer/x``)."""
    top, _, rest = rel.partition("/")
    if top in mapped:
        return mapped[top].replace(".", "/") + "/" + rest
    return rel


def _mapped() -> dict[str, str]:
    import ast

    tree = ast.parse((ROOT / "setup.py").read_text(encoding="utf-8"))
    return next(
        ast.literal_eval(n.value)
        for n in tree.body
        if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") == "MAPPED"
    )


def test_tonekit_is_the_only_top_level_package(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        info = next(n for n in names if n.endswith(".dist-info/top_level.txt"))
        top_level = z.read(info).decode().split()
    tops = {n.split("/")[0] for n in names}
    assert {t for t in tops if not t.endswith(".dist-info")} == {"tonekit"}, sorted(tops)
    assert top_level == ["tonekit"]


def test_the_wheel_version_is_tonekits(wheel):
    """The version is written once (``tonekit.__version__``); the wheel's metadata reads it."""
    import tonekit

    with zipfile.ZipFile(wheel) as z:
        meta = next(n for n in z.namelist() if n.endswith(".dist-info/METADATA"))
        lines = z.read(meta).decode().splitlines()
    assert f"Version: {tonekit.__version__}" in lines
    assert Path(wheel).name.startswith(f"tonekit-{tonekit.__version__}-")


def test_the_wheel_is_typed(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    assert "tonekit/py.typed" in names
    stubs = {n for n in names if n.endswith("/__init__.pyi")}
    assert {"tonekit/renderer/__init__.pyi", "tonekit/io/__init__.pyi"} <= stubs


def test_the_wheel_carries_every_data_file(wheel):
    """Every file of the packages that is not Python (shaders, presets, templates, the
    studio's page, models...) is in the wheel, unless pyproject's exclude-package-data
    leaves it out on purpose."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    excluded = config["tool"]["setuptools"].get("exclude-package-data", {})
    mapped = _mapped()
    folders = ("tonekit", *mapped)
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    missing = []
    for rel in _tree_files():
        if rel.split("/")[0] not in folders or rel.endswith(".py"):
            continue
        path = _install_path(rel, mapped)
        dropped = any(
            fnmatch.fnmatch(path, package.replace(".", "/") + "/" + pattern)
            for package, patterns in excluded.items()
            for pattern in patterns
        )
        if not dropped and path not in names:
            missing.append(path)
    assert not missing, missing


@pytest.mark.gl
def test_the_installed_wheel_renders_lists_and_exports(installed, tmp_path):
    """From the unpacked wheel alone (not the source tree): a render (shaders, presets,
    built-in models), the preset list and a GLSL export (templates)."""
    code = textwrap.dedent(
        f"""
        import json, sys
        import tonekit, tonekit.renderer
        site = {str(installed)!r}
        assert tonekit.__file__.startswith(site), tonekit.__file__
        assert tonekit.renderer.__file__.startswith(site), tonekit.renderer.__file__
        from tonekit.cli import main
        for argv in (
            ["render", "builtin:sphere", "--size", "16x16", "-o", "s.png"],
            ["presets", "list", "--json"],
            ["export", "--preset", "classic_toon", "--target", "glsl", "--size", "16x16",
             "-o", "glsl-out"],
        ):
            try:
                main(argv)
            except SystemExit as exc:
                assert exc.code in (0, None), (argv, exc.code)
        """
    )
    env = {**os.environ, "PYTHONPATH": str(installed), "TONEKIT_QUIET": "1"}
    res = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert res.returncode == 0, res.stdout + res.stderr
    assert (tmp_path / "s.png").is_file()
    assert (tmp_path / "glsl-out" / "glsl" / "330" / "look.frag").is_file()
    assert '"name": "hologram"' in res.stdout
