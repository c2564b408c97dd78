"""``tonekit render``: X-Toon render of a model with a tone texture (PNG, GIF/MP4, EXR AOVs).

Every option is validated and a bad value is reported as one line naming the option and
the value (exit status != 0, no traceback). Files are written atomically by tonekit.io.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import click

import generators
from tonekit import io

from ._options import SIZE, VECTOR3, parse_generator_sets, split_assignment

#: Multi-frame formats a --texture may be an animated sequence in.
_SEQUENCE_EXTS = (".gif", ".tif", ".tiff", ".exr")
#: --param keys that are Look fields rather than detail-source parameters.
_LOOK_FIELDS = ("shape_amount",)
_STRING_PARAMS = ("highlight_model",)


def save_frame(frame, path, aov_path=None) -> None:
    """Write ``frame.color`` (PNG 8-bit, or any tonekit.io format) and optionally its AOVs (EXR).

    Examples
    --------
    >>> # save_frame(r.render(model, tone), "out.png", "out_aov.exr")
    """
    io.write_image(path, frame.color)
    if aov_path is not None:
        io.write_channels(aov_path, frame.aov_channels())


def _bad(option: str, value, why: str):
    return click.BadParameter(f"{value!r}: {why}", param_hint=option)


def parse_light(text: str):
    """``dir:X,Y,Z[:I]`` or ``point:X,Y,Z[:I]`` -> renderer.Light."""
    from renderer import Light, RendererError

    parts = text.split(":")
    if len(parts) not in (2, 3) or parts[0] not in ("dir", "directional", "point"):
        raise _bad("--light", text, "expected dir:X,Y,Z[:INTENSITY] or point:X,Y,Z[:INTENSITY]")
    try:
        vec = tuple(float(v) for v in parts[1].split(","))
        intensity = float(parts[2]) if len(parts) == 3 else 1.0
    except ValueError:
        raise _bad("--light", text, "coordinates and intensity must be numbers") from None
    if len(vec) != 3:
        raise _bad("--light", text, "expected 3 comma-separated coordinates")
    try:
        if parts[0] == "point":
            return Light.point(vec, intensity)
        return Light.directional(vec, intensity)
    except RendererError as exc:
        raise _bad("--light", text, str(exc)) from None


def parse_background(text: str) -> tuple[float, float, float, float]:
    """``transparent``, ``R,G,B[,A]`` in [0, 1], or ``#RRGGBB[AA]``."""
    t = text.strip().lower()
    if t == "transparent":
        return (1.0, 1.0, 1.0, 0.0)
    if t.startswith("#"):
        if not re.fullmatch(r"#([0-9a-f]{6}|[0-9a-f]{8})", t):
            raise _bad("--background", text, "expected #RRGGBB or #RRGGBBAA")
        vals = [int(t[i : i + 2], 16) / 255.0 for i in range(1, len(t), 2)]
    else:
        try:
            vals = [float(v) for v in t.split(",")]
        except ValueError:
            vals = []
        if len(vals) not in (3, 4) or not all(0.0 <= v <= 1.0 for v in vals):
            raise _bad(
                "--background",
                text,
                "expected R,G,B[,A] with values in [0, 1], #RRGGBB[AA] or 'transparent'",
            )
    return tuple(vals) + ((1.0,) if len(vals) == 3 else ())


def _parse_params(assignments) -> tuple[dict, dict]:
    """--param key=value -> (detail-source params, Look fields)."""
    params, fields = {}, {}
    for text in assignments:
        key, value = split_assignment(text, "--param")
        if key in _STRING_PARAMS:
            params[key] = value.strip()
            continue
        try:
            number = float(value)
        except ValueError:
            raise _bad("--param", text, f"{key} must be a number") from None
        if not math.isfinite(number):
            raise _bad("--param", text, f"{key} must be finite")
        if key == "smooth_iterations":
            if number != int(number):
                raise _bad("--param", text, "smooth_iterations must be an integer")
            number = int(number)
        (fields if key in _LOOK_FIELDS else params)[key] = number
    return params, fields


def _load_tone(texture, generator, sets, seed, texture_size, texture_frames, detail_at, *, animate):
    if texture is not None:
        if generator is not None or sets:
            raise click.UsageError("give --texture FILE or --generator NAME [--set ...], not both")
        path = Path(texture)
        if path.suffix.lower() in _SEQUENCE_EXTS:
            seq = io.load_tone_sequence(path, detail_at=detail_at)
            if len(seq) > 1:
                return seq
        return io.load_tone_texture(path, detail_at=detail_at)
    name = generator or "cel"
    if name not in generators.names():
        from generators._registry import unknown_message

        raise click.BadParameter(
            unknown_message("generator", name, generators.names()), param_hint="--generator"
        )
    gen = generators.get(name)
    params = parse_generator_sets(gen, sets)
    w, h = texture_size
    if texture_frames is not None and not gen.animated:
        raise _bad("--texture-frames", texture_frames, f"generator {name!r} is not animated")
    frames = None
    if gen.animated and (animate or texture_frames is not None):
        frames = texture_frames or 16  # an animation loops the texture once
    return gen((h, w), rng=seed, frames=frames, **params)


def _camera(model_bounds, size, eye, target, up, fov, near, far, view=None):
    import numpy as np

    from renderer import Camera, RendererError

    w, h = size
    try:
        if eye is None:
            if target is not None:
                raise click.UsageError("--target needs --eye (without --eye the model is framed)")
            cam = Camera.frame(
                model_bounds,
                **({"direction": view} if view is not None else {}),
                fov=fov if fov is not None else 40.0,
                up=up or (0.0, 1.0, 0.0),
                aspect=w / h,
            )
            if near is None and far is None:
                return cam
            return Camera(
                eye=cam.eye,
                target=cam.target,
                up=cam.up,
                fov=cam.fov,
                near=near if near is not None else cam.near,
                far=far if far is not None else cam.far,
            )
        centre = model_bounds.mean(axis=0)
        tgt = target if target is not None else tuple(centre)
        radius = float(np.linalg.norm(model_bounds[1] - model_bounds[0])) / 2
        dist = float(np.linalg.norm(np.subtract(eye, tgt)))
        return Camera(
            eye=eye,
            target=tgt,
            up=up or (0.0, 1.0, 0.0),
            fov=fov if fov is not None else 40.0,
            near=near if near is not None else max(dist - 2 * radius, dist * 1e-3, 1e-4),
            far=far if far is not None else dist + 2 * radius + 1.0,
        )
    except RendererError as exc:
        raise click.BadParameter(
            str(exc), param_hint="--eye/--target/--up/--fov/--near/--far"
        ) from None


class _OneLineErrors(click.Command):
    """Usage errors as one ``Error: ...`` line (no usage banner), like every other user error."""

    def parse_args(self, ctx, args):
        try:
            return super().parse_args(ctx, args)
        except click.UsageError as exc:
            raise click.ClickException(exc.format_message()) from None

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except click.UsageError as exc:
            raise click.ClickException(exc.format_message()) from None


@click.command(cls=_OneLineErrors)
@click.argument("model", metavar="[MODEL|builtin:NAME]", required=False)
@click.option(
    "--preset",
    default=None,
    metavar="NAME|FILE",
    help="Start from an effect preset (tonekit presets list); options given here override it.",
)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False),
    required=True,
    help="Output image (.png .tif .exr .webp); .gif/.mp4 with --frames.",
)
@click.option(
    "--texture",
    type=click.Path(dir_okay=False),
    default=None,
    help="Tone texture file (multi-frame GIF/TIFF/EXR = animated).",
)
@click.option(
    "--detail-at",
    type=click.Choice(["top", "bottom"]),
    default="top",
    show_default=True,
    help="Where the --texture file keeps full detail.",
)
@click.option("--generator", default=None, help="Tone texture generator (default: cel).")
@click.option(
    "--set", "sets", multiple=True, metavar="KEY=VALUE", help="Generator parameter; repeatable."
)
@click.option(
    "--texture-size",
    type=SIZE,
    default="256x128",
    show_default=True,
    help="Generated texture size WIDTHxHEIGHT.",
)
@click.option(
    "--texture-frames",
    type=click.IntRange(min=1, max=1024),
    default=None,
    help="Frames of an animated generator's texture (default 16).",
)
@click.option(
    "--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Generator seed."
)
@click.option(
    "--x",
    "x_source",
    type=click.Choice(
        ["lambert", "lambert_sum", "half_lambert", "light_direction_key", "light_direction_normal"]
    ),
    default="lambert",
    show_default=True,
    help="Tone source x.",
)
@click.option(
    "--detail",
    "detail_source",
    type=click.Choice(
        ["constant", "depth", "focus", "orientation", "highlight", "angle", "light_direction"]
    ),
    default="constant",
    show_default=True,
    help="Detail source D (attribute map).",
)
@click.option(
    "--param",
    "params",
    multiple=True,
    metavar="KEY=VALUE",
    help="Look parameter: c, z_min, z_max, r, focus, s, highlight_model, "
    "shape_amount, smooth_iterations; repeatable.",
)
@click.option(
    "--shape",
    type=click.Choice(["sphere", "ellipsoid", "smooth"]),
    default=None,
    help="Shape abstraction of the normals.",
)
@click.option("--shape-detail", is_flag=True, help="Drive the shape amount by D.")
@click.option("--per-vertex", is_flag=True, help="Evaluate x and D per vertex.")
@click.option(
    "--size", type=SIZE, default="512x512", show_default=True, help="Image size WIDTHxHEIGHT."
)
@click.option("--eye", type=VECTOR3, default=None, help="Camera position X,Y,Z.")
@click.option("--target", type=VECTOR3, default=None, help="Camera target X,Y,Z.")
@click.option(
    "--view",
    type=VECTOR3,
    default=None,
    help="Without --eye: frame the model seen from this direction X,Y,Z "
    "(from the model toward the camera; default: the built-in's front, else 0.3,0.2,1).",
)
@click.option("--up", type=VECTOR3, default=None, help="Camera up X,Y,Z.")
@click.option(
    "--fov",
    type=click.FloatRange(min=1.0, max=179.0),
    default=None,
    help="Vertical field of view in degrees (default 40).",
)
@click.option("--near", type=click.FloatRange(min=0.0, min_open=True), default=None)
@click.option("--far", type=click.FloatRange(min=0.0, min_open=True), default=None)
@click.option(
    "--light",
    "lights",
    multiple=True,
    metavar="dir:X,Y,Z[:I]|point:X,Y,Z[:I]",
    help="A light; repeatable; the first is the key light.",
)
@click.option("--blend", is_flag=True, help="Multiply with the model's colours (linear light).")
@click.option(
    "--alpha",
    type=click.Choice(["opaque", "naive", "front", "layered"]),
    default="opaque",
    show_default=True,
    help="Transparency mode.",
)
@click.option("--outline", is_flag=True, help="Draw silhouettes and creases.")
@click.option(
    "--outline-width",
    type=click.FloatRange(min=0.0, min_open=True, max=16.0),
    default=1.0,
    show_default=True,
)
@click.option(
    "--background",
    default="1,1,1,1",
    show_default=True,
    help="R,G,B[,A] in [0,1], #RRGGBB[AA] or 'transparent'.",
)
@click.option(
    "--samples",
    type=click.Choice(["1", "2", "4", "8", "16"]),
    default="4",
    show_default=True,
    help="MSAA samples.",
)
@click.option(
    "--frames",
    type=click.IntRange(min=1, max=10000),
    default=None,
    help="Render an animation of F frames (GIF, MP4, multi-frame TIFF/EXR).",
)
@click.option(
    "--fps",
    type=click.FloatRange(min=0.0, min_open=True, max=240.0),
    default=12.0,
    show_default=True,
)
@click.option(
    "--time",
    "time_",
    type=float,
    default=0.0,
    show_default=True,
    help="Time in texture frames (animated textures).",
)
@click.option(
    "--aov",
    type=click.Path(dir_okay=False),
    default=None,
    help="Also write the AOVs (first frame) as a multi-channel .exr.",
)
def render(
    model,
    preset,
    output,
    texture,
    detail_at,
    generator,
    sets,
    texture_size,
    texture_frames,
    seed,
    x_source,
    detail_source,
    params,
    shape,
    shape_detail,
    per_vertex,
    size,
    eye,
    target,
    view,
    up,
    fov,
    near,
    far,
    lights,
    blend,
    alpha,
    outline,
    outline_width,
    background,
    samples,
    frames,
    fps,
    time_,
    aov,
):
    """Render MODEL (a file or builtin:NAME) with a tone texture.

    \b
    Examples:
      tonekit render builtin:spot -o spot.png --generator cel --detail depth
      tonekit render cow.obj -o cow.png --texture tone.png --blend --aov cow.exr
      tonekit render builtin:sphere -o holo.gif --generator hologram --frames 24
      tonekit render --preset hologram -o holo.png --alpha naive
    """
    import numpy as np

    from renderer import Look, Outline, Renderer, RendererError, load_model, model_bounds
    from renderer.models import builtin_view

    if not math.isfinite(time_):
        raise _bad("--time", time_, "must be finite")
    if aov is not None and Path(aov).suffix.lower() != ".exr":
        raise _bad("--aov", aov, "AOVs are written as a multi-channel .exr")
    out_ext = Path(output).suffix.lower()
    if frames is not None and out_ext not in (".gif", ".mp4", ".tif", ".tiff", ".exr"):
        raise _bad("--output", output, "an animation (--frames) needs .gif, .mp4, .tif or .exr")
    if frames is None and out_ext == ".mp4" and preset is None:
        raise _bad("--output", output, ".mp4 needs --frames")
    look_params, fields = _parse_params(params)
    light_list = [parse_light(t) for t in lights] or None
    bg = parse_background(background)
    if texture is not None and texture_frames is not None:
        raise _bad("--texture-frames", texture_frames, "applies to --generator, not --texture")
    given = _given_options(click.get_current_context())
    tone = None
    if preset is None or texture is not None or generator is not None:
        tone = _load_tone(  # with a preset, only an explicit texture replaces its own
            texture,
            generator,
            sets,
            seed,
            texture_size,
            texture_frames,
            detail_at,
            animate=frames is not None or preset is not None,
        )
    if preset is not None:
        from tonekit.presets import load_preset

        chosen = load_preset(preset)
        chosen = chosen.override(
            _preset_overrides(
                given,
                options=dict(
                    x_source=x_source,
                    detail_source=detail_source,
                    shape=shape,
                    shape_detail=shape_detail,
                    per_vertex=per_vertex,
                    blend=blend,
                    alpha=alpha,
                    outline=outline,
                    outline_width=outline_width,
                    background=bg,
                    samples=int(samples),
                    texture_size=texture_size,
                    seed=seed,
                    frames=frames,
                    fps=fps,
                ),
                look_params=look_params,
                fields=fields,
                sets=sets,
                preset=chosen,
            )
        )
        model = model or chosen.model
    else:
        chosen = None
        try:
            look = Look(
                x_source=x_source,
                detail_source=detail_source,
                params=look_params,
                shape=shape,
                shape_amount=fields.get("shape_amount"),
                shape_detail=shape_detail,
                per_vertex=per_vertex,
                blend=blend,
                alpha=alpha,
                outline=Outline(width=outline_width) if outline else None,
                background=bg,
                samples=int(samples),
            )
        except RendererError as exc:
            hint = "--param" if str(exc).startswith("param") else "--param/--shape"
            raise click.BadParameter(str(exc), param_hint=hint) from None
    if model is None:
        raise click.UsageError("give a MODEL (a file or builtin:NAME) or a --preset")
    meshes = load_model(model)
    bounds = model_bounds(meshes).astype(np.float64)
    if view is not None and eye is not None:
        raise click.UsageError("give --eye or --view, not both")
    if view is None and eye is None:
        view = builtin_view(model)  # e.g. Spot from its front, not its back
    camera = _camera(bounds, size, eye, target, up, fov, near, far, view)
    animated_out = out_ext in (".gif", ".mp4") or frames is not None
    if chosen is not None:
        settings = chosen.render_settings(camera=camera, bounds=bounds, texture=tone)
        tone, look = settings.texture, settings.look
        count = settings.frames if animated_out else 1
        steps = [
            (
                light_list or list(settings.lights[k]),
                time_ if "time_" in given and count == 1 else settings.times[k],
            )
            for k in range(count)
        ]
    else:
        n_tex = tone.shape[0] if tone.ndim == 4 else 1
        if frames is not None and n_tex == 1:
            raise _bad(
                "--frames",
                frames,
                "needs an animated texture (an animated --generator, "
                "or a multi-frame --texture); with a static one every frame is the same",
            )
        count = frames or 1
        # One loop of the texture over the animation: frame i samples t = time + i F_tex / F.
        steps = [(light_list, time_ + i * n_tex / count) for i in range(count)]
    images, first = [], None
    with Renderer(size=size) as r:
        for i, (frame_lights, t) in enumerate(steps):
            f = r.render(
                meshes,
                tone,
                camera=camera,
                lights=frame_lights,
                look=look,
                time=t,
                aovs=aov is not None and i == 0,
            )
            if first is None:
                first = f
            images.append(f.color)
    if not animated_out:
        save_frame(first, output, aov)
        click.echo(f"wrote {output} ({size[0]}x{size[1]})" + (f" and {aov}" if aov else ""))
        return
    io.write_frames(output, np.stack(images), fps=fps if chosen is None else settings.fps)
    if aov is not None:
        io.write_channels(aov, first.aov_channels())
    click.echo(
        f"wrote {output} ({len(images)} frames, {size[0]}x{size[1]})"
        + (f" and {aov}" if aov else "")
    )


def _given_options(ctx: click.Context) -> set[str]:
    """Names of the options the user gave (not left at their defaults)."""
    from click.core import ParameterSource

    return {
        name
        for name in ctx.params
        if ctx.get_parameter_source(name) not in (None, ParameterSource.DEFAULT)
    }


#: Command-line option -> dotted preset key it overrides.
_PRESET_KEYS = {
    "x_source": "look.x_source",
    "detail_source": "look.detail_source",
    "shape": "look.shape",
    "shape_detail": "look.shape_detail",
    "per_vertex": "look.per_vertex",
    "blend": "look.blend",
    "alpha": "look.alpha",
    "samples": "look.samples",
    "seed": "texture.seed",
    "frames": "animation.frames",
    "fps": "animation.fps",
}


def _preset_overrides(
    given: set[str], *, options: dict, look_params: dict, fields: dict, sets, preset
) -> dict:
    """The preset changes that the options the user gave ask for.

    ``--set`` without ``--generator`` sets the preset's own generator parameters.
    """
    changes = {key: options[opt] for opt, key in _PRESET_KEYS.items() if opt in given}
    if "background" in given:
        changes["look.background"] = list(options["background"])
    if sets and "generator" not in given and "texture" not in given:
        name = preset.texture["generator"]
        if name is None:
            raise click.UsageError("--set: this preset's texture is a file, not a generator")
        gen_params = parse_generator_sets(generators.get(name), sets)
        changes.update({f"texture.params.{k}": v for k, v in gen_params.items()})
    if "texture_size" in given:
        w, h = options["texture_size"]
        changes["texture.shape"] = [h, w]
    if "outline" in given or "outline_width" in given:
        changes["look.outline"] = {"width": options["outline_width"]} if options["outline"] else {}
    changes.update({f"look.params.{k}": v for k, v in look_params.items()})
    changes.update({f"look.{k}": v for k, v in fields.items()})
    return changes
