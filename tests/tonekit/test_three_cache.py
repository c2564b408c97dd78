"""three.js from npm into tonekit's cache: the import map, the files a page needs, errors."""

from __future__ import annotations

import pytest

from tonekit import three_cache


def test_import_map_points_three_and_its_addons_at_one_package():
    m = three_cache.import_map("./three")
    assert m["imports"]["three"] == "./three/build/three.module.js"
    assert m["imports"]["three/addons/"] == "./three/examples/jsm/"


def test_a_missing_npm_is_named(tmp_path, monkeypatch):
    monkeypatch.setenv(three_cache.CACHE_ENV, str(tmp_path / "cache"))
    monkeypatch.setenv("PATH", str(tmp_path))  # no npm here
    with pytest.raises(three_cache.ThreeError, match="npm is not on PATH"):
        three_cache.three_dir()
    assert not (tmp_path / "cache" / f"three-{three_cache.THREE_VERSION}").exists()


def test_a_failed_install_leaves_no_half_installed_package(tmp_path, monkeypatch):
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "npm").write_text("#!/bin/sh\necho 'npm ERR! network unreachable' >&2\nexit 1\n")
    (fake / "npm").chmod(0o755)
    monkeypatch.setenv(three_cache.CACHE_ENV, str(tmp_path / "cache"))
    monkeypatch.setenv("PATH", str(fake))
    with pytest.raises(three_cache.ThreeError, match="network unreachable"):
        three_cache.three_dir()
    assert list((tmp_path / "cache").iterdir()) == []


def test_page_files_follow_the_relative_imports(tmp_path):
    root = tmp_path / "three"
    for rel, text in {
        "build/three.module.js": 'export * from "./three.core.js";\n',
        "build/three.core.js": "export const REVISION = '187';\n",
        "examples/jsm/loaders/GLTFLoader.js": (
            'import { Mesh } from "three";\nimport { toTrianglesDrawMode } from '
            '"../utils/BufferGeometryUtils.js";\n'
        ),
        "examples/jsm/utils/BufferGeometryUtils.js": "export function toTrianglesDrawMode() {}\n",
        "examples/jsm/controls/OrbitControls.js": "import { Controls } from 'three';\n",
        "examples/jsm/unused.js": "",
    }.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    files = three_cache.page_files(root)
    assert "build/three.core.js" in files and "examples/jsm/utils/BufferGeometryUtils.js" in files
    assert "examples/jsm/unused.js" not in files and files[0] == "LICENSE"
