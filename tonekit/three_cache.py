"""three.js from the npm registry, installed once into tonekit's cache folder.

three.js is never copied into the repository: the three.js export and ``tonekit studio``
use a pinned version that :func:`three_dir` installs on first use with ``npm install``
into ``$TONEKIT_CACHE/three-<version>/`` (default ``~/.cache/tonekit``). Pages find it
through an import map (:func:`import_map`); :func:`copy_three` copies the few module
files a page imports beside it, so that an exported folder works offline.
"""

from __future__ import annotations

import json
import os
import posixpath
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from tonekit.errors import TonekitError

#: The three.js release every page is written and tested against.
THREE_VERSION = "0.187.0"
#: Where the pages find three.js when it is not bundled: the same npm package, from a CDN
#: that serves the npm registry's files.
THREE_CDN_URL = f"https://cdn.jsdelivr.net/npm/three@{THREE_VERSION}/"
#: The modules the pages import, relative to the package root; :func:`page_files` adds
#: the modules they import in turn.
THREE_ENTRIES = (
    "build/three.module.js",
    "examples/jsm/loaders/GLTFLoader.js",
    "examples/jsm/controls/OrbitControls.js",
)
_RELATIVE_IMPORT = re.compile(r"""(?:import|export)\s[^'"]*?from\s*['"](\.{1,2}/[^'"]+)['"]""")
CACHE_ENV = "TONEKIT_CACHE"


class ThreeError(TonekitError):
    """three.js cannot be installed (no npm, no registry) or its cache is broken."""


def cache_dir() -> Path:
    """``$TONEKIT_CACHE``, else ``~/.cache/tonekit``."""
    root = os.environ.get(CACHE_ENV)
    return Path(root).expanduser() if root else Path.home() / ".cache" / "tonekit"


def _package_root(prefix: Path) -> Path:
    return prefix / "node_modules" / "three"


def _installed_version(root: Path) -> str | None:
    try:
        return json.loads((root / "package.json").read_text())["version"]
    except (OSError, ValueError, KeyError):
        return None


def three_dir(*, install: bool = True) -> Path:
    """The root of the cached three.js package (``.../node_modules/three``).

    Installs it on first use: ``npm install three@THREE_VERSION`` into a temporary folder
    in the cache, renamed into place when complete, so an interrupted install leaves no
    half-installed package behind.

    Raises
    ------
    ThreeError
        npm is not on PATH, or the install failed (the message carries npm's last line).
    """
    prefix = cache_dir() / f"three-{THREE_VERSION}"
    root = _package_root(prefix)
    if _installed_version(root) == THREE_VERSION and all(
        (root / f).is_file() for f in THREE_ENTRIES
    ):
        return root
    if not install:
        raise ThreeError(f"three.js {THREE_VERSION} is not installed in {prefix}")
    npm = shutil.which("npm")
    if npm is None:
        raise ThreeError(
            f"three.js {THREE_VERSION} is installed from the npm registry on first use, and "
            "npm is not on PATH: install Node.js and npm (Debian: apt-get install npm), or "
            f"set {CACHE_ENV} to a cache that holds three-{THREE_VERSION}"
        )
    prefix.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".three-{THREE_VERSION}-", dir=prefix.parent))
    try:
        (tmp / "package.json").write_text('{"name": "tonekit-three-cache", "private": true}\n')
        proc = subprocess.run(
            [
                npm,
                "install",
                "--no-audit",
                "--no-fund",
                "--prefix",
                str(tmp),
                f"three@{THREE_VERSION}",
            ],
            capture_output=True,
            text=True,
            check=False,
        )
        if proc.returncode != 0 or _installed_version(_package_root(tmp)) != THREE_VERSION:
            last = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or ["no output"]
            raise ThreeError(
                f"npm install three@{THREE_VERSION} failed (exit {proc.returncode}): {last[0]}"
            )
        if prefix.exists():
            shutil.rmtree(prefix)
        tmp.rename(prefix)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return root


def import_map(base_url: str) -> dict:
    """The import map under which ``import * as THREE from "three"`` and
    ``"three/addons/..."`` resolve to the package at ``base_url`` (ending in ``/``)."""
    base = base_url if base_url.endswith("/") else base_url + "/"
    return {
        "imports": {
            "three": base + "build/three.module.js",
            "three/addons/": base + "examples/jsm/",
        }
    }


def page_files(root: Path | None = None) -> list[str]:
    """Every file of the package the pages load: :data:`THREE_ENTRIES` and the modules they
    import, followed through relative imports (``from "./x.js"``), plus the licence."""
    root = three_dir() if root is None else root
    seen: set[str] = set()
    todo = list(THREE_ENTRIES)
    while todo:
        rel = todo.pop()
        if rel in seen:
            continue
        seen.add(rel)
        text = (root / rel).read_text(encoding="utf-8")
        for spec in _RELATIVE_IMPORT.findall(text):
            todo.append(posixpath.normpath(posixpath.join(posixpath.dirname(rel), spec)))
    return ["LICENSE", *sorted(seen)]


def copy_three(dest: Path) -> Path:
    """Copy the files the pages load (:func:`page_files`) to ``dest``, keeping the package's
    layout, so that ``import_map("./three/")`` works offline. Returns ``dest``."""
    root = three_dir()
    for rel in page_files(root):
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(root / rel, target)
    return dest
