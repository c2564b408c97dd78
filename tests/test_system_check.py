"""scripts/check_system.sh: checks the system packages, installs them when it can.

The script's tools are faked on a PATH of their own: ``ldconfig`` (whose cache lists the
EGL libraries once the fake ``apt-get`` has "installed" them), ``id``, ``sudo`` and
``apt-get`` (which log how they were called), so every path runs without touching the
machine. The Mesa DRI driver is looked for on the real disk.
"""

import glob
import os
import shutil
import subprocess
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "check_system.sh"
BASH = shutil.which("bash")
EGL = "libegl1 libegl-mesa0"
HAVE_DRI = any(
    glob.glob(p)
    for p in (
        "/usr/lib/*/dri/swrast_dri.so",
        "/usr/lib/dri/swrast_dri.so",
        "/usr/lib/*/libgallium*.so",
    )
)


def _run(path_dirs: str, env=None, cwd=None):
    return subprocess.run(
        [BASH, str(SCRIPT)],
        env={"PATH": path_dirs, **(env or {})},
        capture_output=True,
        text=True,
        check=False,
        cwd=cwd,
    )


def test_passes_on_this_machine():
    res = _run("/usr/sbin:/usr/bin:/sbin:/bin", {"TONEKIT_NO_INSTALL": "1"})
    assert res.returncode == 0, res.stderr
    assert res.stderr == ""


class FakeSystem:
    """A PATH of fake tools; ``log`` lists the commands apt-get and sudo were given."""

    def __init__(
        self, root: Path, *, uid: int, sudo_ok: bool, apt=True, apt_ok=True, installs=True
    ):
        self.bin = root / "bin"
        self.bin.mkdir()
        self.state = root / "installed"
        self.log = root / "log"
        self.log.touch()
        for tool in ("grep", "env", "true"):
            os.symlink(shutil.which(tool), self.bin / tool)
        libs = "libEGL.so.1 (libc6,x86-64) => /x\\nlibEGL_mesa.so.0 (libc6,x86-64) => /x"
        self._tool("ldconfig", f'[ -e "{self.state}" ] && printf "{libs}\\n"; exit 0')
        self._tool("id", f'[ "$1" = -u ] && echo {uid}')
        self._tool(
            "sudo",
            f'echo "sudo $*" >> "{self.log}"\n'
            + ('[ "$1" = -n ] && shift\nexec "$@"' if sudo_ok else "exit 1"),
        )
        if apt:
            install = f'[ "$1" = install ] && : > "{self.state}"\n' if installs else ""
            self._tool(
                "apt-get",
                f'echo "apt-get $* DEBIAN_FRONTEND=$DEBIAN_FRONTEND uid=$(id -u)" >> "{self.log}"\n'
                + install
                + ("exit 0" if apt_ok else '[ "$1" = install ] && exit 100; exit 0'),
            )

    def _tool(self, name, body):
        path = self.bin / name
        path.write_text(f"#!/bin/sh\n{body}\n")
        path.chmod(0o755)

    def run(self, **env):
        return _run(str(self.bin), env)

    def calls(self) -> list[str]:
        return self.log.read_text().splitlines()


needs_dri = pytest.mark.skipif(not HAVE_DRI, reason="the Mesa DRI driver is checked on disk")


@needs_dri
def test_root_installs_what_is_missing_and_says_so(tmp_path):
    fake = FakeSystem(tmp_path, uid=0, sudo_ok=False)
    res = fake.run()
    assert res.returncode == 0, res.stderr
    assert f"installing system packages with apt-get: {EGL}" in res.stderr
    calls = fake.calls()
    assert calls[0].startswith("apt-get update")
    assert calls[1].startswith(f"apt-get install -y -qq --no-install-recommends {EGL}")
    assert "DEBIAN_FRONTEND=noninteractive" in calls[1]
    assert not any(c.startswith("sudo") for c in calls)  # root needs no sudo
    assert "install them with" not in res.stderr
    assert fake.run().stderr == ""  # now present: nothing to do, nothing said


@needs_dri
def test_passwordless_sudo_installs(tmp_path):
    fake = FakeSystem(tmp_path, uid=1000, sudo_ok=True)
    res = fake.run()
    assert res.returncode == 0, res.stderr
    calls = fake.calls()
    assert "sudo -n true" in calls
    assert any(
        c.startswith("sudo -n env DEBIAN_FRONTEND=noninteractive apt-get install") for c in calls
    )
    assert any(c.startswith("apt-get install") for c in calls)


@pytest.mark.parametrize(
    ("kw", "env"),
    [
        ({"uid": 1000, "sudo_ok": False}, {}),  # sudo would ask for a password
        ({"uid": 0, "sudo_ok": False, "apt": False}, {}),  # not a Debian/Ubuntu system
        ({"uid": 0, "sudo_ok": False}, {"TONEKIT_NO_INSTALL": "1"}),  # asked only to check
    ],
)
def test_prints_the_install_line_when_it_cannot_install(tmp_path, kw, env):
    fake = FakeSystem(tmp_path, **kw)
    res = fake.run(**env)
    assert res.returncode == 1
    assert f"install them with:  sudo apt-get install -y {EGL}" in res.stderr
    assert not any(c.startswith("apt-get") for c in fake.calls())  # nothing was run


@needs_dri
def test_a_failed_install_prints_the_line(tmp_path):
    fake = FakeSystem(tmp_path, uid=0, sudo_ok=False, apt_ok=False)
    res = fake.run()
    assert res.returncode == 1
    assert f"apt-get could not install: {EGL}" in res.stderr
    assert f"sudo apt-get install -y {EGL}" in res.stderr


@needs_dri
def test_python_without_venv_support_adds_python3_venv(tmp_path):
    fake = FakeSystem(tmp_path, uid=1000, sudo_ok=False)
    fake._tool("python3", "exit 1")  # Debian's python3 without python3-venv: no ensurepip
    res = fake.run(VENV=str(tmp_path / "no-venv-yet"))
    assert res.returncode == 1
    assert f"sudo apt-get install -y {EGL} python3-venv" in res.stderr
    venv = tmp_path / "venv" / "bin"
    venv.mkdir(parents=True)
    (venv / "python").symlink_to(shutil.which("true"))  # a venv exists: no need
    res = fake.run(VENV=str(tmp_path / "venv"))
    assert "python3-venv" not in res.stderr


@needs_dri
def test_an_install_that_leaves_them_missing_prints_the_line(tmp_path):
    fake = FakeSystem(tmp_path, uid=0, sudo_ok=False, installs=False)  # apt-get "succeeds"
    res = fake.run()
    assert res.returncode == 1
    assert f"still missing after apt-get: {EGL}" in res.stderr
    assert f"sudo apt-get install -y {EGL}" in res.stderr
