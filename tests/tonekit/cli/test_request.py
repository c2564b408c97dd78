"""render, shade and export read their options once into a frozen request; one camera
option table; -q and --max-memory from the shared options on every command."""

from __future__ import annotations

import dataclasses

import click
import pytest
from click.testing import CliRunner

from tonekit.camera_options import CAMERA_OPTION, FIXED, FRAMING
from tonekit.cli import cli
from tonekit.cli._options import Params, max_memory_option, quiet_option
from tonekit.cli._preset_options import PresetRequest, resolve_preset
from tonekit.cli.export import ExportRequest, export
from tonekit.cli.render import RenderRequest, render
from tonekit.cli.shade import ShadeRequest, shade


def _defaults(command: click.Command, **given) -> dict:
    """What click passes a command when only ``given`` is on the command line."""
    params = {p.name: (() if p.multiple else p.default) for p in command.params}
    for p in command.params:  # click converts the string defaults (--size 512x512)
        if isinstance(params[p.name], str) and p.type is not click.STRING:
            params[p.name] = p.type.convert(params[p.name], p, None)
    params.update(given)
    return params


@pytest.mark.parametrize(
    ("command", "request_type", "given"),
    [
        (render, RenderRequest, {"output": "x.png"}),
        (shade, ShadeRequest, {"passes_path": "p.exr", "output": "x.png"}),
        (export, ExportRequest, {"export_target": "glsl", "output": "out"}),
    ],
)
def test_every_option_is_read_into_the_request(command, request_type, given):
    params = Params(_defaults(command, **given))
    req = request_type.from_params(params)
    params.check_all_read()  # an option no request reads would do nothing
    with pytest.raises(dataclasses.FrozenInstanceError):
        req.output = "other"  # type: ignore[misc]


def test_an_option_nobody_reads_is_caught():
    params = Params(_defaults(render, output="x.png", stray=1))
    RenderRequest.from_params(params)
    with pytest.raises(AssertionError, match="stray"):
        params.check_all_read()


def test_the_request_is_not_consumed():
    """Resolving the preset reads the request; a second resolution gives the same preset
    (the old opts dict was emptied by each helper in turn)."""
    params = _defaults(
        render,
        output="x.png",
        preset="hologram",
        look__alpha="naive",
        seed=3,
        lights=("dir:0,1,0",),
    )
    req = RenderRequest.from_params(params)
    a, b = resolve_preset(req.preset), resolve_preset(req.preset)
    assert a.look() == b.look() and a.look().alpha == "naive"
    assert a.texture["seed"] == b.texture["seed"] == 3
    assert req.preset.look.fields == {"alpha": "naive"} and req.preset.lights == ("dir:0,1,0",)


def test_a_request_can_be_written_by_hand():
    req = PresetRequest(preset="xtoon_lod")
    assert resolve_preset(req).look().detail_source == "depth"


def _option(command: click.Command, name: str) -> click.Option:
    return next(p for p in command.params if p.name == name)


def test_the_camera_flags_come_from_the_camera_table():
    for command, names in ((render, FRAMING), (export, FRAMING), (shade, FIXED)):
        for name in names:
            opt = _option(command, name)
            assert CAMERA_OPTION[name].doc.lower() in opt.help.lower(), (command.name, name)
    assert "--camera-target" in _option(export, "target").opts  # --target: what to export for
    assert "--target" in _option(render, "target").opts
    assert not {p.name for p in shade.params} & {"view", "near", "far"}  # a fixed camera


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--fov", "200"], "expected a number in [1, 179], got '200'"),
        (["--near", "0"], "expected a number in (0, inf], got '0'"),
        (["--eye", "1,2"], "expected [x, y, z] (a list of 3 numbers), got '1,2'"),
        (["--up", "0,nan,1"], "got '0,nan,1'"),
    ],
)
def test_a_bad_camera_value_is_one_line_naming_the_flag(args, needle, tmp_path):
    res = CliRunner().invoke(
        cli, ["render", "builtin:sphere", "-o", str(tmp_path / "x.png"), *args]
    )
    assert res.exit_code == 2
    assert needle in res.output and args[0] in res.output, res.output
    assert len(res.output.strip().splitlines()) == 1


def test_quiet_and_max_memory_are_the_shared_options_on_every_command():
    shared_quiet = click.command()(quiet_option(lambda **k: None)).params[0]
    shared_memory = click.command()(max_memory_option(lambda **k: None)).params[0]
    ctx = click.Context(cli)
    commands = {name: cli.get_command(ctx, name) for name in ("render", "shade", "export")}
    commands["texture sheet"] = cli.get_command(ctx, "texture").get_command(ctx, "sheet")
    for name, command in commands.items():
        quiet, memory = _option(command, "quiet"), _option(command, "max_memory")
        assert (quiet.opts, quiet.help) == (shared_quiet.opts, shared_quiet.help), name
        assert (memory.opts, memory.help) == (shared_memory.opts, shared_memory.help), name


def test_shade_refuses_a_texture_over_the_memory_budget(tmp_path):
    """shade checks the budget before any work (it had no --max-memory)."""
    res = CliRunner().invoke(
        cli,
        ["shade", str(tmp_path / "p.exr"), "-o", str(tmp_path / "x.png"), "--generator",
         "noise", "--texture-frames", "1000", "--max-memory", "64M"],
    )  # fmt: skip
    assert res.exit_code == 1, res.output
    assert "over the memory budget of 64.0 MiB" in res.output and "--max-memory" in res.output
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--background", "2,0,0"], "'--background': expected a colour [r, g, b] or [r, g, b, a]"),
        (["--background", "#ff00"], "got '#ff00'"),
        (["--outline", "--outline-width", "40"], "'--outline-width': expected a number in (0, 16]"),
        (["--shape-amount", "-1"], "'--shape-amount': expected a number in [0, 1], got '-1'"),
    ],
)
def test_look_numbers_and_colours_are_checked_by_their_descriptor(args, needle, tmp_path):
    out = tmp_path / "x.png"
    res = CliRunner().invoke(cli, ["render", "builtin:sphere", "-o", str(out), *args])
    assert res.exit_code == 2 and needle in res.output, res.output
    assert not out.exists()


def test_an_automatic_look_number_can_be_asked_for_by_name():
    params = _defaults(render, output="x.png", preset="hatching_tam")
    params["look__pattern_scale"] = _option(render, "look__pattern_scale").type.convert(
        "auto", None, None
    )
    req = RenderRequest.from_params(params)
    assert resolve_preset(req.preset).look().pattern_scale is None
    params["look__pattern_scale"] = 2.0
    assert resolve_preset(RenderRequest.from_params(params).preset).look().pattern_scale == 2.0
