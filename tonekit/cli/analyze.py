"""``tonekit analyze``: measure the stylisation of an image, a render or a tone texture.

The table (or ``--json``, a flat object of metric -> number, null where undefined) is the
same for every mode. ``--texture`` adds each metric's unit and meaning, and a verdict line
per property a tone texture claims (:func:`tonekit.analysis.texture_qa.texture_verdicts`);
``--strict`` makes a failed required property exit with status 3.
"""

from __future__ import annotations

import json
import math
import warnings

import click
import numpy as np
from rich.console import Console
from rich.table import Table

from tonekit import analysis, io
from tonekit.errors import TonekitError
from tonekit.outputs import Outputs
from tonekit.passes import PassesError, camera_from_json, read_passes

from ._common import OneLineCommand, option_errors
from ._names import Choice
from ._options import PASSES_MAP_OPTION

#: Exit status of ``--strict`` when a required property of the texture does not hold
#: (1 is a user error such as a missing file, 2 a usage error).
EXIT_CHECK_FAILED = 3

_MASKS = ("auto", "coverage", "alpha", "all")


def _json_value(v):
    """Floats for JSON: NaN and infinities (undefined metrics) become null."""
    v = float(v)
    return v if math.isfinite(v) else None


def _fmt(v: float) -> str:
    if not math.isfinite(v):
        return "n/a" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if v == int(v) and abs(v) < 1e9:
        return str(int(v))
    return f"{v:.4g}"


def read_aovs(path, passes_map: str = "auto", camera_json=None) -> dict:
    """The AOVs of ``path``: tonekit's own AOV EXR as it is, or another renderer's passes
    read through a channel map (as ``tonekit shade`` reads them), with depth 0 and normal 0
    off the model and world-space normals turned to view space by the camera."""
    try:
        passes = read_passes(path, passes=passes_map)
    except PassesError:
        if passes_map != "auto":
            raise
        # no normal pass: tonekit's AOV names, whichever of them the file holds
        return analysis.aovs_from_channels(io.read_layers(path)[0])
    if passes.bound.map.name == "tonekit":
        return analysis.aovs_from_channels(passes.channels)
    a = passes.arrays
    cov = a.get("coverage")
    if cov is None:
        cov = (np.linalg.norm(a["normal"], axis=-1) > 1e-6).astype(np.float32)
    aovs = {"coverage": np.clip(cov, 0, 1).astype(np.float32)}
    off = aovs["coverage"] <= 0
    if "depth" in a:
        aovs["depth"] = np.where(off, 0.0, a["depth"]).astype(np.float32)
    if "uv" in a:
        aovs["uv"] = a["uv"].astype(np.float32)
    n = a["normal"].astype(np.float64)
    n = n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)
    if passes.space == "world":
        camera = camera_from_json(camera_json)[0] if camera_json else passes.camera
        if camera is None:
            warnings.warn(
                "--aov: world-space normals and no camera (--camera CAMERA.json): the normal "
                "and angle AOVs are left out",
                stacklevel=2,
            )
            return aovs
        n = n @ np.asarray(camera.view_matrix(), np.float64)[:3, :3].T
    aovs["normal"] = np.where(off[..., None], 0.0, n).astype(np.float32)
    return aovs


def _pick_mask(kind: str, image: np.ndarray, aovs: dict):
    """The mask a frame report uses, from ``--mask``."""
    has_alpha = image.ndim == 3 and image.shape[2] in (2, 4)
    if kind == "auto":
        if "coverage" in aovs:
            return None  # frame_report's own default
        if has_alpha and (image[..., -1] <= 0.0).any() and (image[..., -1] > 0.0).any():
            kind = "alpha"  # a render over a transparent background: measure the object
        else:
            kind = "all"
    if kind == "coverage":
        if "coverage" not in aovs:
            raise TonekitError("--mask: 'coverage' needs --aov FRAME.exr with a coverage channel")
        return None
    if kind == "alpha":
        if not has_alpha:
            raise TonekitError(
                f"--mask: 'alpha' needs an image with alpha, got {image.shape[2]} channels"
            )
        return image[..., -1] > 0.0
    return np.ones(image.shape[:2], dtype=bool)


class _Strict(click.ClickException):
    """``--strict``: a required property failed (the verdicts are already printed)."""

    exit_code = EXIT_CHECK_FAILED


def _print_texture(title: str, result: dict, verdicts, console) -> None:
    table = Table()
    table.add_column("metric", style="bold", no_wrap=True)
    table.add_column("value", justify="right", no_wrap=True)
    table.add_column("unit", no_wrap=True)
    table.add_column("meaning")
    for k, v in result.items():
        table.add_row(k, _fmt(v), *analysis.TEXTURE_METRICS.get(k, ("", "")))
    console.print(title, style="bold", highlight=False, soft_wrap=True)
    console.print(table)
    click.echo("verdicts (tiling is required only along the --tileable axes):")
    for v in verdicts:
        note = "" if v.required else "; not required"
        click.echo(f"  {v.claim}: {'yes' if v.ok else 'no'} ({v.evidence}{note})")


@click.command(cls=OneLineCommand)
@click.argument("image", type=click.Path(dir_okay=False))
@click.option(
    "--aov",
    "aov_path",
    type=click.Path(dir_okay=False),
    default=None,
    help="EXR with the render's AOV channels (x, D, depth, alpha, coverage, normal.*, uv.*), "
    "or another renderer's passes (Blender's view layers, or any --passes map).",
)
@PASSES_MAP_OPTION
@click.option(
    "--camera",
    "camera_json",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="CAMERA.json",
    help="The camera of world-space --aov passes (for their normals in view space).",
)
@click.option("--texture", "as_texture", is_flag=True, help="Check IMAGE as a tone texture.")
@click.option(
    "--sequence",
    "as_sequence",
    is_flag=True,
    help="Measure IMAGE as a frame sequence (GIF, multi-frame TIFF/EXR, MP4): coverage "
    "over time, flicker, hole coherence.",
)
@click.option(
    "--detail-at",
    type=Choice(["top", "bottom"]),
    default="top",
    show_default=True,
    help="With --texture: the row holding full detail (jot-lib textures: bottom).",
)
@click.option(
    "--mask",
    "mask_kind",
    type=Choice(_MASKS),
    default="auto",
    show_default=True,
    help="Pixels to measure: the coverage AOV, alpha > 0, or all (auto: coverage if given, "
    "else alpha if the background is transparent, else all).",
)
@click.option("--json", "as_json", is_flag=True, help="Print a JSON object instead of a table.")
@click.option(
    "--plot",
    "plot_path",
    type=click.Path(dir_okay=False),
    default=None,
    help="Write a PNG chart: response curves vs each AOV (needs --aov), or the texture's profiles.",
)
@click.option(
    "--bins", type=click.IntRange(2, 200), default=12, show_default=True, help="Bins for --plot."
)
@click.option(
    "--tileable",
    type=Choice(["x", "y", "xy"]),
    default=None,
    help="With --texture: the pattern should tile along these axes (then the seam verdicts "
    "are required).",
)
@click.option(
    "--strict",
    is_flag=True,
    help="With --texture: exit with status 3 when a required property fails (tone rises "
    "along x, values within [0, 1], tiling along the --tileable axes).",
)
def analyze(
    image,
    aov_path,
    passes_map,
    camera_json,
    as_texture,
    as_sequence,
    detail_at,
    mask_kind,
    as_json,
    plot_path,
    bins,
    tileable,
    strict,
):
    """Measure IMAGE: tone levels, detail, strokes, dots, alpha, AOV correlations.

    With --texture, IMAGE is checked as a tone texture: each metric is shown with its
    unit and meaning, then one verdict line per property (yes/no with the numbers).
    --json prints the same metrics as one flat JSON object (metric -> number; null where
    a metric is undefined, e.g. a correlation with a constant); the verdicts are not in
    it, but --strict still sets the exit status.

    \b
    Examples:
      tonekit analyze render.png --aov render.exr
      tonekit analyze render.png --aov render.exr --json --plot curves.png
      tonekit analyze ramp.png --texture --strict
      tonekit analyze dissolve.gif --sequence --plot coverage.png
    """
    if as_texture and as_sequence:
        raise TonekitError("--texture, --sequence: choose one")
    if (strict or tileable) and not as_texture:
        raise TonekitError(f"{'--strict' if strict else '--tileable'}: only used with --texture")
    outs = Outputs(inputs={"IMAGE": image, "--aov": aov_path})
    if plot_path:
        plot_path = outs.add(plot_path, option="--plot", formats=(".png",))
    with outs.commit():
        verdicts = _analyze(
            image,
            (aov_path, passes_map, camera_json),
            as_texture,
            as_sequence,
            detail_at,
            mask_kind,
            as_json,
            plot_path and outs.stage(plot_path),
            bins,
            tileable,
        )
    if plot_path:
        click.echo(f"wrote {plot_path}", err=as_json)
    failed = [v.claim for v in verdicts if v.required and not v.ok]
    if strict and failed:
        raise _Strict(
            f"--strict: {len(failed)} required propert{'y' if len(failed) == 1 else 'ies'} "
            f"failed: {', '.join(failed)}"
        )


def _analyze(
    image,
    aov_read,
    as_texture,
    as_sequence,
    detail_at,
    mask_kind,
    as_json,
    plot_path,
    bins,
    tileable,
):
    """Measure, print, and write the plot (to a staged path); returns the texture verdicts."""
    aov_path = aov_read[0]

    verdicts = []
    if as_sequence:
        if aov_path:
            raise TonekitError("--aov: not used with --sequence")
        with option_errors({"path": "IMAGE"}):
            frames = io.read_frames(image)
        if frames.shape[-1] not in (2, 4):
            raise TonekitError(
                f"--sequence: '{image}' has no alpha channel; coverage and holes need alpha"
            )
        result = analysis.sequence_report(frames)
        if plot_path:
            covered = analysis.covered_fraction(frames)
            flick = analysis.flicker(frames) if len(frames) > 1 else np.zeros(0)
            analysis.plots.write_sequence_png(plot_path, covered, flick, f"sequence {image}")
        title = f"sequence {image} ({len(frames)} frames, {frames.shape[2]}x{frames.shape[1]})"
    elif as_texture:
        if aov_path:
            raise TonekitError("--aov: not used with --texture (a texture has no AOVs)")
        with option_errors({"path": "IMAGE"}):
            stored = io.read_image(image)  # the values as stored: a float EXR may leave [0, 1]
        if stored.shape[0] == 1:  # a 1D toon ramp, as io.load_tone_texture reads it
            stored = np.repeat(stored, 64, axis=0)
        tex = io.as_tone_texture(stored, detail_at=detail_at)
        result = analysis.texture_report(tex)
        verdicts = analysis.texture_verdicts(
            result,
            tileable=tileable or "",
            value_range=(float(stored.min()), float(stored.max())),
        )
        if plot_path:
            analysis.plots.write_profiles_png(
                plot_path, analysis.texture_profiles(tex), f"tone texture {image}"
            )
        title = f"tone texture {image} ({tex.shape[1]}x{tex.shape[0]})"
    else:
        with option_errors({"path": "IMAGE"}):
            color = io.read_image(image)
        aovs = {}
        if aov_path:
            with option_errors({"path": "--aov"}):
                aovs = read_aovs(*aov_read)
        mask = _pick_mask(mask_kind, color, aovs)
        result = analysis.frame_report(color, aovs or None, mask=mask)
        if plot_path:
            if not aovs:
                raise TonekitError("--plot: response curves need --aov FRAME.exr")
            curves = analysis.response_curves(color, aovs, mask=mask, bins=bins)
            if not curves:
                raise TonekitError(
                    f"--aov: '{aov_path}' has none of the channels depth, normal, D, x to plot"
                )
            analysis.plots.write_curves_png(plot_path, curves, f"{image}: mean per AOV bin")
        title = f"{image} ({color.shape[1]}x{color.shape[0]}, {color.shape[2]} channels)"

    if as_json:
        click.echo(json.dumps({k: _json_value(v) for k, v in result.items()}, indent=2))
    elif as_texture:
        _print_texture(title, result, verdicts, Console())
    else:
        table = Table()
        table.add_column("metric", style="bold")
        table.add_column("value", justify="right")
        for k, v in result.items():
            table.add_row(k, _fmt(v))
        console = Console()
        console.print(title, style="bold", highlight=False, soft_wrap=True)
        console.print(table)
    return verdicts
