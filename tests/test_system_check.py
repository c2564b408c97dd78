"""scripts/check_system.sh: the set-up check that names the packages to install."""

import subprocess
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "check_system.sh"


def _run(path_dirs: str):
    return subprocess.run(
        ["bash", str(SCRIPT)],
        env={"PATH": path_dirs},
        capture_output=True,
        text=True,
        check=False,
    )


def test_passes_on_this_machine():
    res = _run("/usr/sbin:/usr/bin:/sbin:/bin")
    assert res.returncode == 0, res.stderr


def test_missing_egl_prints_the_install_line(tmp_path):
    fake = tmp_path / "ldconfig"  # an ldconfig whose cache lists no EGL library
    fake.write_text("#!/bin/sh\nexit 0\n")
    fake.chmod(0o755)
    res = _run(f"{tmp_path}:/usr/bin:/bin")
    assert res.returncode == 1
    assert "sudo apt-get install -y libegl1 libegl-mesa0" in res.stderr
