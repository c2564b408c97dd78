"""The wheel ships every data file the packages read, and tonekit's type hints (py.typed)."""

from __future__ import annotations

import glob
import subprocess
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Folders that install as packages (setup.py maps generators/, renderer/, gallery/).
PACKAGE_ROOTS = ("tonekit", "generators", "renderer", "gallery")


def _patterns() -> list[str]:
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    return data["tool"]["setuptools"]["package-data"]["*"]


def _package_dir(path: Path) -> Path:
    """The nearest folder above ``path`` that is a package (has an ``__init__.py``)."""
    folder = path.parent
    while not (folder / "__init__.py").is_file():
        folder = folder.parent
    return folder


def test_every_data_file_of_a_package_is_package_data():
    tracked = subprocess.run(
        ["git", "ls-files", *PACKAGE_ROOTS], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    patterns = _patterns()
    missing = []
    for name in tracked:
        path = ROOT / name
        if path.suffix == ".py":
            continue
        package = _package_dir(path)
        rel = path.relative_to(package).as_posix()
        shipped = set()
        for pattern in patterns:
            shipped |= set(glob.glob(pattern, root_dir=package, recursive=True))
        if rel not in shipped:
            missing.append(name)
    assert not missing, f"not in [tool.setuptools.package-data]: {missing}"


def test_tonekit_ships_its_type_hints():
    assert (ROOT / "tonekit" / "py.typed").is_file()
    assert "py.typed" in _patterns()
