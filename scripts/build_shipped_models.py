"""Write the shipped models' binary ``.npz`` files from their original files.

Run: ``.venv/bin/python scripts/build_shipped_models.py [--check]``

Each built-in ``spot``, ``bunny``, ``suzanne`` is read from its original file in
``model_sources/`` (in the repository, not installed) through trimesh, exactly as a
user's file is read (:func:`tonekit.renderer.models._loader.read_file`), and its arrays go to
``renderer/models/data/NAME.npz``: positions, faces, UVs, colours and the file's normals
as stored, each in the smallest dtype that holds every value exactly (float32 when no
value changes, else float64; faces uint16 or uint32), the base colour, the texture's
file name under ``data/`` and the original's name and SHA-256. Loading the ``.npz`` gives
the same Mesh, bit for bit, as loading the original (``tests/renderer/test_models_cache.py``).
The zip entries carry a fixed date, so the same originals give the same bytes.

``--check`` writes nothing and exits 1 when a shipped ``.npz`` differs from what the
originals give.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import sys
import zipfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tonekit.renderer.models import _builtins, _materials  # noqa: E402
from tonekit.renderer.models._loader import read_file  # noqa: E402

#: The originals: shipped built-in -> its file (what the ``.npz`` holds), see PROVENANCE.md.
SOURCES_DIR = ROOT / "model_sources"
SOURCES = {
    "spot": SOURCES_DIR / "spot" / "cow.obj",
    "bunny": SOURCES_DIR / "bunny.ply",
    "suzanne": SOURCES_DIR / "suzanne.ply",
}


def _exact(a: np.ndarray, *dtypes) -> np.ndarray:
    """``a`` in the first of ``dtypes`` that holds every value exactly."""
    for dtype in dtypes:
        b = a.astype(dtype)
        if np.array_equal(b.astype(a.dtype), a):
            return b
    return a


def shipped_arrays(name: str) -> dict[str, np.ndarray]:
    """The arrays of ``builtin:NAME``'s ``.npz``, read from its original file."""
    source = SOURCES[name]
    found = read_file(source)
    if len(found.parts) != 1 or found.skipped:
        raise SystemExit(f"{source}: expected one triangle mesh, found {len(found.parts)}")
    _, transform, g = found.parts[0]
    if not np.array_equal(transform, np.eye(4)):
        raise SystemExit(f"{source}: a scene transform; the .npz holds untransformed arrays")
    out = {
        "positions": _exact(g.positions, np.float32),
        "faces": _exact(g.faces, np.uint16, np.uint32),
        "base_color": _exact(g.base_color, np.float32),
    }
    for key in ("uvs", "colors", "face_colors", "normals"):
        value = getattr(g, key)
        if value is not None:
            out[key] = _exact(value, np.float32)
    if g.texture is not None:
        data_dir = _builtins.DATA_DIR.resolve()
        images = [p.resolve() for p in found.dependencies if p.suffix.lower() == ".png"]
        inside = [p for p in images if data_dir in p.parents]
        if len(inside) != 1:
            raise SystemExit(f"{source}: its texture must be one PNG under {data_dir}")
        texture = _materials.load_image(inside[0], source)
        if texture is None or not np.array_equal(texture, g.texture):
            raise SystemExit(f"{inside[0]}: decodes differently from the texture trimesh read")
        out["texture"] = np.array(inside[0].relative_to(data_dir).as_posix())
    out["source"] = np.array(source.relative_to(ROOT).as_posix())
    out["source_sha256"] = np.array(hashlib.sha256(source.read_bytes()).hexdigest())
    return out


def npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """An uncompressed ``.npz`` of ``arrays`` with fixed entry dates (same arrays, same bytes)."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED) as zf:
        for key in sorted(arrays):
            entry = io.BytesIO()
            np.lib.format.write_array(entry, np.asarray(arrays[key], order="C"), allow_pickle=False)
            zf.writestr(
                zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0)), entry.getvalue()
            )
    return buf.getvalue()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare, write nothing")
    args = ap.parse_args(argv)
    stale = 0
    for name in _builtins.SHIPPED:
        data = npz_bytes(shipped_arrays(name))
        path = _builtins.builtin_path(name)
        same = path.is_file() and path.read_bytes() == data
        if args.check:
            stale += not same
            print(f"{path.relative_to(ROOT)}: {'up to date' if same else 'STALE'}")
        elif not same:
            tmp = path.with_suffix(".npz.tmp")
            tmp.write_bytes(data)
            tmp.replace(path)
            print(f"wrote {path.relative_to(ROOT)} ({len(data) / 1024:.0f} KiB)")
        else:
            print(f"{path.relative_to(ROOT)}: up to date")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
