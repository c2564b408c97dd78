"""Shell completion (issue 18, section 4): click's completion, driven as the shell drives it,
offers the command names, preset names, ``builtin:`` models, generators, choice values and
``--param`` names, and completing the command names imports no command."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.shell_completion import ShellComplete
from tonekit.renderer.models import builtin_names

from tonekit.cli import cli
from tonekit.presets import preset_names

TONEKIT = str(Path(sys.executable).with_name("tonekit"))


def complete(args: list[str], incomplete: str) -> list[str]:
    comp = ShellComplete(cli, {}, "tonekit", "_TONEKIT_COMPLETE")
    return [item.value for item in comp.get_completions(args, incomplete)]


def test_preset_names_are_offered():
    for command in ("render", "shade", "export"):
        assert set(preset_names()) <= set(complete([command, "--preset"], ""))
    assert "hologram" in complete(["render", "--preset"], "holo")
    assert "hologram" in complete(["presets", "show"], "holo")
    assert "classic_toon" not in complete(["render", "--preset"], "holo")


def test_builtin_models_are_offered():
    offered = complete(["render"], "builtin:")
    assert offered[: len(builtin_names())] == [f"builtin:{n}" for n in builtin_names()]
    assert [v for v in complete(["export"], "builtin:s")] == [
        "builtin:sphere",
        "builtin:spot",
        "builtin:suzanne",
    ]


def test_generators_choices_and_names_are_offered():
    assert complete(["render", "--generator"], "hatch") == ["hatching"]
    assert complete(["texture"], "hatch") == ["hatching"]
    assert complete(["render", "--x"], "half") == ["half_lambert"]
    assert complete(["export", "--target"], "") == ["threejs", "glsl", "blender"]
    assert complete(["render", "--param"], "z_") == ["z_min=", "z_max="]
    assert complete(["shade", "p.exr", "--passes"], "bl")[0] == "blender"  # then files
    assert complete([], "ren") == ["render"]
    assert complete(["presets"], "") == ["list", "show"]


def test_set_keys_are_the_generators_parameters():
    assert complete(["render", "--set"], "lev") == ["levels="]  # the default preset's cel
    assert complete(["render", "--generator", "hatching", "--set"], "dark") == ["darkness="]
    tam = complete(["render", "--preset", "hatching_tam", "--set"], "")
    assert "darkness=" in tam and "levels=" not in tam  # the look samples hatching's TAM
    assert complete(["texture", "stipple", "--set"], "dot_r") == ["dot_radius="]
    assert "levels=" in complete(["texture", "hatching", "--set"], "")
    assert "levels=" not in complete(["texture", "hatching", "--tam", "6", "--set"], "")


def test_completion_through_the_environment_as_bash_runs_it():
    env = {
        **os.environ,
        "_TONEKIT_COMPLETE": "bash_complete",
        "COMP_WORDS": "tonekit render --preset holo",
        "COMP_CWORD": "3",
    }
    done = subprocess.run([TONEKIT], env=env, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "plain,hologram" in done.stdout.splitlines()


@pytest.mark.parametrize("shell", ["bash", "zsh", "fish"])
def test_the_completion_scripts_of_the_readme(shell):
    env = {**os.environ, "_TONEKIT_COMPLETE": f"{shell}_source"}
    done = subprocess.run([TONEKIT], env=env, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and "_TONEKIT_COMPLETE" in done.stdout, done.stderr


def test_completing_command_names_imports_no_command():
    """``tonekit <TAB>`` answers from the command table: no command module is imported
    (``tonekit render`` alone brings the renderer)."""
    code = (
        "import sys\n"
        "from click.shell_completion import ShellComplete\n"
        "from tonekit.cli import cli\n"
        "items = ShellComplete(cli, {}, 'tonekit', '_X').get_completions([], '')\n"
        "assert 'render' in [i.value for i in items]\n"
        "loaded = [m for m in ('tonekit.cli.render', 'tonekit.cli.texture', "
        "'tonekit.cli.shade', 'tonekit.renderer.look') if m in sys.modules]\n"
        "print(loaded)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_gallery_figures_are_offered_after_each_comma():
    from tonekit.gallery import scene_names

    assert complete(["gallery", "--only"], "") == scene_names()
    assert complete(["gallery", "--only"], "fig01,fig1") == [
        f"fig01,{n}" for n in scene_names() if n.startswith("fig1")
    ]
