"""Every command in README.md's ```bash blocks runs as written, in order, in one fresh folder.

Rules (so that a reader can trust the README):

- Each line of a ```bash block is one command (a line ending in ``\\`` continues on the
  next); blank lines and comment lines are not commands. It runs with ``bash -c`` exactly
  as written (trailing ``# ...`` comments included), with this virtual environment's
  ``bin`` first on ``PATH`` (as after ``make``), in one temporary folder shared by the
  whole README, so a command may use the files an earlier one wrote. Each must exit 0.
- Not run: ``make ...`` (it sets up ``.venv`` and runs this very suite, or the whole
  gallery; CI runs ``make test`` through ``.ci/run``) and ``sudo``/``apt-get``/``pip``
  lines (they change the machine; ``tests/test_system_check.py`` covers the set-up with
  fake tools). Anything else is run: a command the README shows must work.
- The tests are marked ``gl`` (the README renders): without an OpenGL context they skip.
  ``tonekit gallery`` lines are also marked ``slow`` (seconds each, still in the default run).
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
#: First words of the commands the test does not run (see the module docstring).
NOT_RUN = ("make", "sudo", "apt-get", "apt", "pip", "pip3")


def bash_commands(text: str) -> list[str]:
    """The commands of every ```bash block of ``text``, in order."""
    commands: list[str] = []
    for block in re.findall(r"^```bash[ \t]*\n(.*?)^```", text, flags=re.M | re.S):
        pending = ""
        for line in block.splitlines():
            if pending:
                pending += "\n" + line
            elif line.strip() and not line.lstrip().startswith("#"):
                pending = line
            else:
                continue
            if not pending.endswith("\\"):
                commands.append(pending)
                pending = ""
        if pending:
            commands.append(pending)
    return commands


def program(command: str) -> str:
    """The first word of a command (``tonekit``, ``make``...)."""
    words = shlex.split(command, comments=True)
    return words[0] if words else ""


COMMANDS = bash_commands(README.read_text(encoding="utf-8"))


def test_bash_commands_extraction():
    text = (
        "intro\n```bash\nls -l   # list\n\n# a note\necho a \\\n  b\n```\n"
        "```python\nprint(1)\n```\n```bash\nmake test\n```\n"
    )
    assert bash_commands(text) == ["ls -l   # list", "echo a \\\n  b", "make test"]
    assert [program(c) for c in bash_commands(text)] == ["ls", "echo", "make"]


def test_the_readme_names_the_installed_packages():
    """Prose and inline code say ``tonekit.renderer``, not the bare top-level name it no
    longer installs under (code blocks import the modules they use)."""
    text = re.sub(r"^```.*?^```", "", README.read_text(encoding="utf-8"), flags=re.M | re.S)
    old = re.findall(r"(?<![\w./-])(?:renderer|generators|gallery)\.[A-Za-z_]\w*", text)
    assert not old, old


def test_the_readme_has_commands_to_run():
    assert [c for c in COMMANDS if program(c) == "tonekit"], "no tonekit command found"


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """One folder for the whole README: later commands use earlier commands' files."""
    return tmp_path_factory.mktemp("readme")


def _marks(command: str):
    marks = [pytest.mark.gl]
    if program(command) in NOT_RUN:
        marks.append(pytest.mark.skip(reason=f"'{program(command)}' lines are not run here"))
    if re.match(r"\s*tonekit\s+gallery\b", command):
        marks.append(pytest.mark.slow)
    return marks


@pytest.mark.parametrize(
    "command",
    [pytest.param(c, marks=_marks(c), id=c.split("#")[0].strip()[:60]) for c in COMMANDS],
)
def test_command_runs_as_written(command, folder):
    bin_dir = str(Path(sys.executable).parent)
    env = {**os.environ, "PATH": bin_dir + os.pathsep + os.environ.get("PATH", "")}
    env.pop("TONEKIT_MAX_MEMORY", None)
    res = subprocess.run(
        ["bash", "-c", command],
        cwd=folder,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert res.returncode == 0, (
        f"README command failed (exit {res.returncode}) in {folder}:\n  {command}\n"
        f"stdout:\n{res.stdout[-2000:]}\nstderr:\n{res.stderr[-2000:]}"
    )


def test_the_scene_file_the_readme_shows_is_the_one_shipped():
    """The README's scene section shows ``gallery/scenes/worlds/spot_bunny.toml`` as it is
    (its commands render the shipped file): the two must not drift apart."""
    text = README.read_text(encoding="utf-8")
    shipped = (README.parent / "gallery" / "scenes" / "worlds" / "spot_bunny.toml").read_text()
    blocks = re.findall(r"^```toml[ \t]*\n(.*?)^```", text, flags=re.M | re.S)
    assert shipped in blocks
