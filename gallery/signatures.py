"""The measurable signature of each figure (DESIGN.md's table), computed from AOVs and colour.

Each function takes the scene's renders (``{name: Rendered}``) and the
``[signature]`` table of its scene file as keyword parameters, and returns
named values. Which values must lie where is the scene file's ``[[expect]]``:
no threshold lives here. Every measurement goes through
:mod:`tonekit.analysis`.

A value that checks a shader formula is recomputed from the model's geometry
(:func:`tonekit.gallery.geometry.mesh_normals`: the mesh's own normals at each pixel's
surface point), not from an AOV the shader wrote from the same inputs, so the
check can fail when the shader is wrong.
"""

from __future__ import annotations

import cv2
import numpy as np
from skimage.color import rgb2lab
from skimage.measure import label, regionprops
from skimage.morphology import skeletonize
from tonekit.generators.color import linear_to_srgb, srgb_to_linear
from tonekit.renderer.camera import Light
from tonekit.renderer.gbuffer import MIXED_NORMAL_LENGTH

from tonekit import analysis as an
from tonekit import generators
from tonekit.presets import load_preset

from .geometry import (
    angle_of_view,
    light_vectors,
    mesh_normals,
    occluded_toward,
    world_normals,
    world_positions,
)

SIGNATURES: dict = {}


def signature(name: str):
    def deco(func):
        SIGNATURES[name] = func
        return func

    return deco


# ------------------------------------------------------------------ helpers
def coverage(frame) -> np.ndarray:
    return frame.aovs["coverage"] > 0.5


def interior(mask: np.ndarray, px: int = 2) -> np.ndarray:
    """``mask`` without a rim of ``px`` pixels: AOVs and MSAA colour disagree on silhouettes."""
    if px <= 0:
        return mask
    k = np.ones((2 * px + 1, 2 * px + 1), np.uint8)
    inner = cv2.erode(mask.astype(np.uint8), k).astype(bool)
    return inner if inner.any() else mask


def model_colour(rendered, frame) -> np.ndarray:
    """(H, W, 4) sRGB base colour of the model at each pixel (its texture at the uv AOV)."""
    meshes = [m for m in rendered.model if m.texture is not None]
    if not meshes:
        mesh = rendered.model[0]
        return np.broadcast_to(np.asarray(mesh.base_color, np.float32), frame.color.shape).copy()
    mesh = meshes[0]
    tex = an.sample_texture(mesh.texture, frame.aovs["uv"])
    if tex.shape[-1] == 3:
        tex = np.concatenate([tex, np.ones_like(tex[..., :1])], axis=-1)
    base = np.asarray(mesh.base_color, np.float32)
    rgb = linear_to_srgb(srgb_to_linear(tex[..., :3]) * srgb_to_linear(base[:3]))
    return np.concatenate([rgb, tex[..., 3:] * base[3]], axis=-1).astype(np.float32)


def eq2_dir(frame, camera, lights) -> np.ndarray:
    """Dir = normalize(sum_i (L_i - P)) per pixel (X^2-Toon Eq. 2), world space."""
    p = world_positions(frame, camera)
    s = np.sum([np.asarray(li.vector) * li.intensity for li in lights], axis=0)
    n = float(sum(li.intensity for li in lights))
    d = s[None, None, :] - n * p
    return d / np.clip(np.linalg.norm(d, axis=-1, keepdims=True), 1e-9, None)


def eq2_x(frame, camera, lights, reading: str, normals=None) -> np.ndarray:
    """The tone x of Eq. 2 for one reading of the paper, from the positions (depth AOV)
    and ``normals`` (world space; default: the normal AOV's)."""
    d = eq2_dir(frame, camera, lights)
    if reading == "light_direction_normal":  # x = max(n . Dir, 0)
        n = world_normals(frame, camera) if normals is None else normals
        return np.clip(np.sum(n * d, axis=-1), 0.0, 1.0)
    key = lights[0]  # light_direction_key: x = max(Dir . l_key, 0)
    p = world_positions(frame, camera)
    l_key = np.asarray(key.vector)[None, None, :] - (p if key.kind == "point" else 0.0)
    l_key = l_key / np.clip(np.linalg.norm(l_key, axis=-1, keepdims=True), 1e-9, None)
    return np.clip(np.sum(d * l_key, axis=-1), 0.0, 1.0)


def lambert_key(frame, camera, light, normals=None) -> np.ndarray:
    """n . l for the key light per pixel (unclamped); ``normals`` default: the normal AOV's."""
    n = world_normals(frame, camera) if normals is None else normals
    return np.sum(n * light_vectors(light, world_positions(frame, camera)), axis=-1)


def lambert_x(frame, camera, lights, source: str, normals) -> np.ndarray:
    """The tone x of the Lambert sources (DESIGN.md) for ``lights`` and world ``normals``."""
    p = world_positions(frame, camera)
    dots = [np.sum(normals * light_vectors(li, p), axis=-1) for li in lights]
    if source == "lambert":
        return np.clip(dots[0], 0.0, 1.0)
    if source == "half_lambert":
        return np.clip(0.5 * dots[0] + 0.5, 0.0, 1.0)
    if source == "lambert_sum":
        total = sum(
            li.intensity * np.clip(d, 0.0, None) for li, d in zip(lights, dots, strict=True)
        )
        return np.clip(total, 0.0, 1.0)
    raise an.AnalysisError(f"lambert_x: x_source {source!r} is not a Lambert source")


def geometry_normals(rendered, frame, mask) -> np.ndarray:
    """The model's own normals at the pixels of ``mask`` (see :mod:`tonekit.gallery.geometry`)."""
    return mesh_normals(frame, rendered.camera, rendered.model, mask=mask)[0]


def light_term(rendered, frame) -> np.ndarray:
    """The look's light term recomputed from the AOVs: Eq. 2 for the light-direction
    sources, n . l of the key light otherwise."""
    source = rendered.settings.look.x_source
    lights = list(rendered.settings.lights[0])
    if source.startswith("light_direction"):
        return eq2_x(frame, rendered.camera, lights, source)
    return lambert_key(frame, rendered.camera, lights[0])


def chromatic(image, mask, min_chroma: float) -> np.ndarray:
    """Pixels of ``mask`` whose CIELAB chroma is at least ``min_chroma``."""
    lab = rgb2lab(np.clip(image[..., :3], 0.0, 1.0))
    return mask & (np.hypot(lab[..., 1], lab[..., 2]) >= min_chroma)


def ink_map(frame, mask, *, paper_pct: float, ink_pct: float, window: int):
    """Local ink density: the share of ink pixels in a ``window`` box, over ``mask`` only.

    Ink is luma below the midpoint between the paper level (``paper_pct``
    percentile of luma on the model) and the ink level (``ink_pct``
    percentile): the threshold follows the render, whose ink is lightened
    where the texture is partly transparent. Returns (map, threshold).
    """
    y = an.luma(frame.color)
    paper, ink = np.percentile(y[mask], [paper_pct, ink_pct])
    thr = 0.5 * (float(paper) + float(ink))
    m = mask.astype(np.float32)
    k = (window, window)
    num = cv2.boxFilter(((y < thr) & mask).astype(np.float32), -1, k, normalize=False)
    den = cv2.boxFilter(m, -1, k, normalize=False)
    return num / np.clip(den, 1.0, None), thr


def _depth_share(frame, mask, lo: float, hi: float) -> np.ndarray:
    """Pixels of ``mask`` whose depth lies between the lo and hi quantiles of its depth."""
    d = frame.aovs["depth"]
    q = np.quantile(d[mask], [lo, hi])
    return mask & (d >= q[0]) & (d <= q[1])


def _far_fade(frame, mask, far_share: float) -> dict:
    alpha = frame.aovs["alpha"]
    far = _depth_share(frame, mask, 1.0 - far_share, 1.0)
    near = _depth_share(frame, mask, 0.0, far_share)
    return {
        "rho_alpha_depth": an.spearman(alpha, frame.aovs["depth"], mask=mask),
        "alpha_near": float(alpha[near].mean()),
        "alpha_far": float(alpha[far].mean()),
    }


# ------------------------------------------------------------------ figures
def requested_levels(preset) -> int:
    """The band count the preset's texture recipe asks for (its ``levels``, else the
    generator's default): read from the recipe, not from the texture made of it."""
    t = preset.to_dict()["texture"]
    if t.get("generator") is None:
        raise an.AnalysisError("tone_levels: the texture is a file; give [signature] levels")
    params = t.get("params") or {}
    if "levels" in params:
        return int(params["levels"])
    for p in generators.get(t["generator"]).params:
        if p.name == "levels":
            return int(p.default)
    raise an.AnalysisError(
        f"tone_levels: generator {t['generator']!r} has no levels; give [signature] levels"
    )


@signature("tone_levels")
def tone_level_count(renders, *, rim: int = 2, levels: int | None = None, peak_width=0.02):
    """Fig. 1: the distinct, flat tone levels of the render = the bands the preset asks for.

    ``tone_levels`` counts the modes of the render's luma histogram on the model;
    ``flat_share`` is the share of the model's pixels within ``peak_width`` of one
    of them (hard cel bands: nearly all; a smooth ramp: few). ``levels`` (default:
    the preset's recipe) is the band count asked for.
    """
    r = renders["main"]
    fr = r.frame
    m = interior(coverage(fr), rim)
    asked = requested_levels(r.preset) if levels is None else int(levels)
    found, _ = an.tone_modes(fr.color, mask=m, peak_width=peak_width)
    y = an.luma(fr.color)[m]
    if len(found):
        flat = float(np.mean(np.min(np.abs(y[:, None] - found[None, :]), axis=1) <= peak_width))
    else:
        flat = 0.0
    return {
        "tone_levels": float(len(found)),
        "requested_levels": float(asked),
        "levels_minus_requested": float(len(found) - asked),
        "flat_share": flat,
    }


@signature("alpha_vs_depth")
def alpha_vs_depth(renders, *, far_share: float = 0.2):
    """Fig. 3: alpha falls with distance (Spearman rho(alpha, depth) strongly negative)."""
    fr = renders["main"].frame
    out = _far_fade(fr, coverage(fr), far_share)
    out["alpha_drop"] = out["alpha_near"] - out["alpha_far"]
    return out


@signature("alpha_vs_angle")
def alpha_vs_angle(renders, *, share: float = 0.2, rim: int = 1):
    """Fig. 4: alpha falls with the angle to the look-at vector (Eq. 1).

    The angle is Eq. 1 with the mesh's own normals (not the normal AOV);
    ``d_matches_eq1`` compares the D AOV with 1 - a / 180 deg from it.
    """
    r = renders["main"]
    fr = r.frame
    m = interior(coverage(fr), rim)
    angle = angle_of_view(geometry_normals(r, fr, m), r.camera)
    alpha = fr.aovs["alpha"]
    q = np.quantile(angle[m], [share, 1.0 - share])
    return {
        "rho_alpha_angle": an.spearman(alpha, angle, mask=m),
        "alpha_facing": float(alpha[m & (angle <= q[0])].mean()),
        "alpha_grazing": float(alpha[m & (angle >= q[1])].mean()),
        "d_matches_eq1": float(np.abs(fr.aovs["D"] - (1.0 - angle / 180.0))[m].mean()),
    }


@signature("light_direction")
def light_direction(renders, *, rim: int = 2, readings: dict | None = None):
    """Fig. 7: the x AOV equals Eq. 2 recomputed from positions and the mesh's normals;
    moving the lights changes the image.

    ``readings`` maps a render name to the reading of Eq. 2 it shows
    (default ``light_direction_normal``).
    """
    reading_of = dict(readings or {})
    normals = {}
    out = {}
    main = renders["main"]
    for name, r in renders.items():
        if name == "moved":
            continue
        fr = r.frame
        m = interior(coverage(fr), rim)
        # Eq. 2 of the reading the figure names for this render (the scene's, not the
        # look's: a render that computes something else must not match)
        reading = reading_of.get(name, "light_direction_normal")
        lights = list(r.settings.lights[0])
        n = normals[name] = geometry_normals(r, fr, m)
        err = np.abs(fr.aovs["x"] - eq2_x(fr, r.camera, lights, reading, n))[m]
        out[f"eq2_error_{name}"] = float(err.mean())
        out[f"eq2_error_p99_{name}"] = float(np.quantile(err, 0.99))
    # the two readings really differ on this scene (else the choice would not matter)
    fr = main.frame
    m = interior(coverage(fr), rim)
    lights = list(main.settings.lights[0])
    n = normals["main"]
    out["readings_difference"] = float(
        np.abs(
            eq2_x(fr, main.camera, lights, "light_direction_normal", n)
            - eq2_x(fr, main.camera, lights, "light_direction_key", n)
        )[m].mean()
    )
    moved = renders["moved"].frame
    both = coverage(fr) | coverage(moved)
    out["light_move_change"] = float(
        np.abs(an.luminance(fr.color) - an.luminance(moved.color))[both].mean()
    )
    out["light_move_x_change"] = float(np.abs(fr.aovs["x"] - moved.aovs["x"])[m].mean())
    return out


@signature("texture_blending")
def texture_blending(renders, *, min_chroma: float = 5.0):
    """Fig. 8: the model texture's chroma shows only with blending on."""
    out = {}
    ref_fr = renders["on"].frame
    m = coverage(ref_fr)
    model = model_colour(renders["on"], ref_fr)
    tex_chroma = an.mean_chroma(model, mask=m)
    out["model_chroma"] = tex_chroma
    coloured = chromatic(model, m, min_chroma)  # where the model texture has a colour
    for name in ("off", "on"):
        fr = renders[name].frame
        mm = coverage(fr)
        out[f"chroma_ratio_{name}"] = an.mean_chroma(fr.color, mask=mm) / max(tex_chroma, 1e-6)
        out[f"hue_distance_{name}"] = an.hue_histogram_distance(
            fr.color, model, mask=coloured & mm, reference_mask=coloured, min_chroma=min_chroma
        )
        out[f"rho_lum_model_{name}"] = an.spearman(
            an.luminance(fr.color), an.luminance(model), mask=interior(mm)
        )
    return out


@signature("mean_alpha")
def mean_alpha(renders):
    """Fig. 9: the model sits at half detail, so its mean alpha is about 0.5."""
    fr = renders["main"].frame
    m = coverage(fr)
    return {
        "alpha_mean": float(fr.aovs["alpha"][m].mean()),
        "D_mean": float(fr.aovs["D"][m].mean()),
        "alpha_std": float(fr.aovs["alpha"][m].std()),
    }


def _front_reference(opaque, alpha, background) -> np.ndarray:
    """Nearest surface only, blended over the background in linear light (straight alpha)."""
    a = alpha[..., None]
    bg = np.asarray(background, np.float32)
    src = srgb_to_linear(opaque.color[..., :3])
    premult = src * a + srgb_to_linear(bg[:3]) * bg[3] * (1.0 - a)
    out_a = a + bg[3] * (1.0 - a)
    rgb = linear_to_srgb(premult / np.clip(out_a, 1e-6, None))
    return np.concatenate([rgb, out_a], axis=-1).astype(np.float32)


@signature("leakage")
def leakage(renders, *, rim: int = 2, tol: float = 0.02):
    """Fig. 11: hidden surfaces leak through with naive blending, not with ``front``."""
    ref_r = renders["reference"]
    fr = ref_r.frame
    m = interior(coverage(fr), rim)
    ref = _front_reference(fr, fr.aovs["alpha"], ref_r.settings.look.background)
    out = {}
    for name in ("naive", "front"):
        res = an.hidden_surface_leakage(renders[name].frame.color, ref, mask=m, tol=tol)
        out[f"leak_fraction_{name}"] = res["fraction"]
        out[f"leak_mean_{name}"] = res["mean_difference"]
    return out


@signature("hf_vs_detail")
def hf_vs_detail(renders, *, rim: int = 3, share: float = 0.3):
    """Fig. 12: high-frequency energy rises as the detail D falls."""
    fr = renders["main"].frame
    m = interior(coverage(fr), rim)
    hf = an.local_maps(fr.color, fr.aovs, mask=coverage(fr))["hf"]
    hf = np.where(np.isfinite(hf), hf, 0.0)  # NaN off the model: not measured
    d = fr.aovs["D"]
    q = np.quantile(d[m], [share, 1.0 - share])
    low, high = float(hf[m & (d <= q[0])].mean()), float(hf[m & (d >= q[1])].mean())
    return {
        "rho_hf_D": an.spearman(hf, d, mask=m),
        "hf_low_D": low,
        "hf_high_D": high,
        "hf_ratio": low / max(high, 1e-12),
    }


@signature("inverse_lighting")
def inverse_lighting(renders, *, reference_preset: str = "classic_toon", rim: int = 2):
    """Fig. 13: luminance falls where n.l of the reference preset's lights rises, and the
    render is lit by those very lights.

    n . l comes from the mesh's normals and the reference's lights resolved for this
    camera. ``x_error_reference_lights`` compares the x AOV (the tone the shader used)
    with the reference look's x for those lights: near 0 only when the render's lights
    (and tone source) are the reference's, whatever its light tables say.
    """
    r = renders["main"]
    fr = r.frame
    m = interior(coverage(fr), rim)
    ref = load_preset(reference_preset)
    lights = ref.lights(0, camera=r.camera, bounds=r.bounds)
    n = geometry_normals(r, fr, m)
    x_ref = lambert_x(fr, r.camera, lights, ref.look().x_source, n)
    return {
        "rho_lum_ndotl": an.spearman(
            an.luminance(fr.color), lambert_key(fr, r.camera, lights[0], n), mask=m
        ),
        "x_error_reference_lights": float(np.abs(fr.aovs["x"] - x_ref)[m].mean()),
    }


@signature("terminator")
def terminator(
    renders, *, threshold: float = 0.35, window: float = 0.03, min_model: float = 0.15, rim: int = 2
):
    """Fig. 14/15: a sharp shadow terminator at ``threshold`` in x, the dark side at low x.

    The model's own texture is divided out (blending multiplies in linear light),
    leaving the tone factor, so the spots of the cow do not count as shadow.
    """
    r = renders["main"]
    fr = r.frame
    model = model_colour(r, fr)
    lum_model = an.luminance(model)
    m = interior(coverage(fr), rim) & (lum_model > min_model)
    factor = an.luminance(fr.color) / np.clip(lum_model, 1e-6, None)
    x = fr.aovs["x"]
    shadow = float(np.median(factor[m & (x < threshold - window)]))
    lit = float(np.median(factor[m & (x > threshold + window)]))
    below = m & (x >= threshold - window) & (x < threshold)
    above = m & (x > threshold) & (x <= threshold + window)
    # share of the shadow-to-lit change that happens within +-window of the terminator
    jump = float(np.median(factor[above]) - np.median(factor[below]))
    dark = m & (factor < 0.5 * (shadow + lit))
    return {
        "terminator_contrast": lit / max(shadow, 1e-6),
        "terminator_sharpness": jump / max(lit - shadow, 1e-6),
        "dark_below_threshold": float(
            np.count_nonzero(dark & (x < threshold)) / max(dark.sum(), 1)
        ),
        "rho_factor_light": an.spearman(factor, light_term(r, fr), mask=m),
        "shadow_fraction": float(dark.sum() / max(m.sum(), 1)),
    }


@signature("stipple")
def stipple(
    renders,
    *,
    far_share: float = 0.25,
    min_alpha: float = 0.5,
    rim: int = 2,
    paper_pct: float = 95.0,
    ink_pct: float = 5.0,
    window: int = 9,
):
    """Fig. 16: dots; their density rises with darkness (low x); far parts transparent."""
    fr = renders["main"].frame
    cov = coverage(fr)
    out = _far_fade(fr, cov, far_share)
    m = interior(cov & (fr.aovs["alpha"] >= min_alpha), rim)
    ink, thr = ink_map(fr, m, paper_pct=paper_pct, ink_pct=ink_pct, window=window)
    dots = an.dot_stats(fr.color, mask=m, threshold=thr)
    out.update(
        {
            "dot_count": dots["count"],
            "dot_density": dots["density"],
            "dot_mean_area": dots["mean_area"],
            "ink_threshold": thr,
            "rho_ink_x": an.spearman(ink, fr.aovs["x"], mask=m),
        }
    )
    return out


@signature("hatching")
def hatching(
    renders,
    *,
    far_share: float = 0.25,
    min_alpha: float = 0.5,
    rim: int = 2,
    sigma: float = 1.0,
    rho: float = 3.0,
    paper_pct: float = 95.0,
    ink_pct: float = 5.0,
    window: int = 9,
):
    """Fig. 17: strokes with a coherent orientation; far parts transparent."""
    fr = renders["main"].frame
    cov = coverage(fr)
    out = _far_fade(fr, cov, far_share)
    m = interior(cov & (fr.aovs["alpha"] >= min_alpha), rim)
    so = an.stroke_orientation(fr.color, mask=m, sigma=sigma, rho=rho)
    ink, thr = ink_map(fr, m, paper_pct=paper_pct, ink_pct=ink_pct, window=window)
    out.update(
        {
            "stroke_coherence": so["coherence"],
            "stroke_local_coherence": so["local_coherence"],
            "ink_threshold": thr,
            "rho_ink_x": an.spearman(ink, fr.aovs["x"], mask=m),
        }
    )
    return out


@signature("bands_and_model")
def bands_and_model(
    renders, *, white: float = 0.6, min_detail: float = 0.5, min_chroma: float = 10.0, rim: int = 2
):
    """Fig. 18: the X-Toon tone bands and the model's texture colours both show."""
    r = renders["main"]
    fr = r.frame
    m = interior(coverage(fr), rim)
    model = model_colour(r, fr)
    lum_model = an.luminance(model)
    plain = m & (lum_model > white) & (fr.aovs["D"] >= min_detail)
    coloured = chromatic(model, m, min_chroma)  # horns, nose, ...: the model's own colours
    return {
        "tone_levels_on_white": float(an.tone_levels(fr.color, mask=plain)),
        "rho_lum_model": an.spearman(an.luminance(fr.color), lum_model, mask=m),
        "rho_lum_x": an.spearman(an.luminance(fr.color), fr.aovs["x"], mask=plain),
        "hue_distance": an.hue_histogram_distance(
            fr.color, model, mask=coloured, reference_mask=coloured, min_chroma=min_chroma
        ),
        "model_coloured_share": float(coloured.sum() / max(m.sum(), 1)),
        "chroma_ratio": an.mean_chroma(fr.color, mask=m) / max(an.mean_chroma(model, mask=m), 1e-6),
    }


@signature("dissolve")
def dissolve(renders, *, threshold: float = 0.5, min_area: int = 16):
    """Fig. 19: the covered share of the model sweeps widely over frames, in coherent blobs."""
    frames = renders["main"].frames
    alpha = np.stack([f.aovs["alpha"] for f in frames])
    masks = np.stack([coverage(f) for f in frames])
    rep = an.sequence_report(alpha, mask=masks, threshold=threshold, min_area=min_area)
    return {
        "covered_min": rep["covered_min"],
        "covered_max": rep["covered_max"],
        "covered_range": rep["covered_range"],
        "hole_large_fraction": rep["hole_large_fraction"],
        "hole_mean_area": rep["hole_mean_area"],
    }


@signature("sheen")
def sheen(renders, *, bright: float = 0.6):
    """Fig. 20: the bright sheen band moves across the surface as the lights move.

    Per frame, the centroid of the bright pixels (linear luminance above
    ``bright``), as a fraction of the model's width on screen.
    """
    frames = renders["main"].frames
    xs, shares = [], []
    for f in frames:
        m = coverage(f)
        cols = np.nonzero(m.any(axis=0))[0]
        width = max(cols[-1] - cols[0], 1)
        b = m & (an.luminance(f.color) > bright)
        shares.append(b.sum() / max(m.sum(), 1))
        if b.any():
            xs.append((np.nonzero(b)[1].mean() - cols[0]) / width)
        else:
            xs.append(np.nan)
    xs = np.asarray(xs)
    ok = ~np.isnan(xs)
    order = (
        an.spearman(
            np.arange(len(xs), dtype=np.float32)[ok][None, :], xs[ok].astype(np.float32)[None, :]
        )
        if ok.sum() > 2
        else float("nan")
    )
    return {
        "band_travel": float(np.nanmax(xs) - np.nanmin(xs)) if ok.any() else float("nan"),
        "band_monotonic": abs(order),
        "bright_share_min": float(np.min(shares)),
        "bright_share_max": float(np.max(shares)),
    }


def _unlit_band_error(frame, sel, texture) -> float:
    """How far the pixels ``sel`` are from ``texture``'s unlit band (x = 0) at their own D.

    A tone texture: the mean over the pixels of the largest sRGB channel difference from
    the texture at (0, D) (:func:`sample_tone_reference`). A tonal art map (its strokes lie
    in object space, not at one texel a pixel): the difference of the pixels' mean
    darkness over white from the art map's darkest level's, at the rows of their D."""
    d = frame.aovs["D"][sel]
    if hasattr(texture, "level_darkness"):
        table = texture.level_darkness()  # (V, L); level L - 1 is x = 0
        r = (1.0 - np.clip(d, 0, 1)) * (table.shape[0] - 1)
        v0 = np.floor(r).astype(int)
        v1 = np.minimum(v0 + 1, table.shape[0] - 1)
        darkest = table[:, -1]
        expected = darkest[v0] * (1 - (r - v0)) + darkest[v1] * (r - v0)
        return float(abs(paper_darkness(frame)[sel].mean() - expected.mean()))
    ref, _ = sample_tone_reference(np.asarray(texture, np.float32), np.zeros_like(d), d)
    got = frame.color[..., :3][sel].astype(np.float64)
    return float(np.abs(got - linear_to_srgb(np.clip(ref, 0, 1))).max(axis=-1).mean())


@signature("receiver_shadows")
def receiver_shadows(
    renders,
    *,
    looks: dict,
    render: str = "main",
    min_light: float = 0.45,
    rim: int = 2,
    edge: int = 3,
    eps: float = 0.01,
):
    """Cast shadows in a scene of several looks: each shadowed receiver takes its own unlit
    band (x = 0) at its own D.

    The shadow is found from the scene's geometry, not from the renderer: each pixel's
    surface point (depth AOV) casts a ray toward the key light (directional) against the
    triangles of every object that casts shadows (:func:`tonekit.gallery.geometry.occluded_toward`,
    ``eps`` times the scene's diagonal of slack). Only points the light faces
    (n . l > ``min_light`` with the mesh's own normal: there the unblocked tone is well
    above the unlit band) count, away from silhouettes (``rim`` px) and from the shadow's
    edge (``edge`` px: the filtered penumbra).

    ``looks`` maps each receiver (an ``[[objects]]`` name) to the preset whose texture it
    must show: a name or a preset file relative to the scene file. Per receiver NAME:
    ``shadow_pixels_NAME`` / ``lit_pixels_NAME`` (pixels measured), ``shadow_error_NAME``
    (the shadowed pixels against that texture's unlit band), ``other_error_NAME`` (the
    same against the nearest of the *other* receivers' unlit bands: it is its own band,
    not one shared dark tone) and ``lit_error_NAME`` (the unblocked pixels against the
    unlit band: the drop is where the geometry blocks the light, not everywhere); and
    ``shadow_agreement``, the share of the measured pixels (every receiver) where the
    renderer's ``shadow`` AOV (< 0.5) says what the rays say.
    """
    rendered = renders[render]
    loaded, world = rendered.extra["loaded"], rendered.extra["world"]
    frame, camera = rendered.frame, rendered.camera
    light = loaded.lights(0)[0]
    if light.kind != "directional":
        raise an.AnalysisError(
            f"receiver_shadows: the key light must be directional, got {light.kind!r}"
        )
    names = [o.spec.name for o in loaded.objects]
    textures = {}
    for name, ref in looks.items():
        if name not in names:
            raise an.AnalysisError(f"receiver_shadows: looks: no object {name!r} in {names}")
        path = world.base / ref if ref.endswith(".toml") else None
        textures[name] = load_preset(path if path is not None else ref).make_texture()
    casters = [m for o in loaded.objects if o.spec.casts_shadows for m in o.meshes]
    every = [m for o in loaded.objects for m in o.meshes]
    diag = float(np.linalg.norm(np.ptp(loaded.bounds, axis=0)))
    on = coverage(frame)
    normals, _ = mesh_normals(frame, camera, every, mask=on)
    points = world_positions(frame, camera)
    toward = np.asarray(light.vector, np.float64) / np.linalg.norm(light.vector)
    facing = on & (normals @ toward > min_light)
    blocked = np.zeros(on.shape, bool)
    blocked[facing] = occluded_toward(
        points[facing] + 0.5 * eps * diag * normals[facing], toward, casters, eps=eps * diag
    )
    kernel = np.ones((2 * edge + 1, 2 * edge + 1), np.uint8)
    out = {}
    # the renderer's own shadow AOV against the rays, off the shadow's edges
    sure = cv2.erode((facing & blocked).astype(np.uint8), kernel).astype(bool)
    sure |= cv2.erode((facing & ~blocked).astype(np.uint8), kernel).astype(bool)
    sure &= interior(on, rim) & (frame.aovs["object"] >= 0)
    agree = (frame.aovs["shadow"][sure] < 0.5) == blocked[sure]
    out["shadow_agreement"] = float(agree.mean()) if sure.any() else float("nan")
    for name, tex in textures.items():
        k = names.index(name)
        mine = interior(on & (frame.aovs["object"] == k), rim) & facing
        shadow = cv2.erode((mine & blocked).astype(np.uint8), kernel).astype(bool)
        lit = cv2.erode((mine & ~blocked).astype(np.uint8), kernel).astype(bool)
        out[f"shadow_pixels_{name}"] = float(shadow.sum())
        out[f"lit_pixels_{name}"] = float(lit.sum())
        nan = float("nan")
        out[f"shadow_error_{name}"] = _unlit_band_error(frame, shadow, tex) if shadow.any() else nan
        out[f"lit_error_{name}"] = _unlit_band_error(frame, lit, tex) if lit.any() else nan
        others = [_unlit_band_error(frame, shadow, t) for n, t in textures.items() if n != name]
        out[f"other_error_{name}"] = float(min(others)) if others and shadow.any() else nan
    return out


__all__ = ["SIGNATURES", "signature"]


def sample_tone_reference(tone: np.ndarray, x: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The tone texture at (x, 1 - D): bilinear between texel centres on premultiplied
    linear colour, as a GPU samples it; straight linear RGB out."""
    h, w = tone.shape[:2]
    lin = srgb_to_linear(tone[..., :3].astype(np.float64)) * tone[..., 3:]
    pre = np.concatenate([lin, tone[..., 3:].astype(np.float64)], -1)
    fx, fy = np.clip(x, 0, 1) * (w - 1), (1.0 - np.clip(d, 0, 1)) * (h - 1)
    x0, y0 = np.floor(fx).astype(int), np.floor(fy).astype(int)
    x1, y1 = np.minimum(x0 + 1, w - 1), np.minimum(y0 + 1, h - 1)
    ax, ay = (fx - x0)[..., None], (fy - y0)[..., None]
    c = (pre[y0, x0] * (1 - ax) + pre[y0, x1] * ax) * (1 - ay) + (
        pre[y1, x0] * (1 - ax) + pre[y1, x1] * ax
    ) * ay
    a = c[..., 3:]
    return np.where(a > 0, c[..., :3] / np.maximum(a, 1e-12), 0.0), a[..., 0]


def _pass_tone_x(x_source: str, n, p, lights) -> np.ndarray:
    """x from the normal pass and the lights, per X-Toon / X^2-Toon, recomputed here."""

    def toward(li):
        v = np.asarray(li.vector, np.float64)
        d = v[None, None, :] - p if li.kind == "point" else np.broadcast_to(v, p.shape)
        return d / np.maximum(np.linalg.norm(d, axis=-1, keepdims=True), 1e-12)

    if x_source == "lambert":
        return np.clip(np.sum(n * toward(lights[0]), -1), 0, 1)
    if x_source == "half_lambert":
        return np.clip(0.5 * np.sum(n * toward(lights[0]), -1) + 0.5, 0, 1)
    if x_source == "light_direction_normal":  # Eq. 2 with directional lights dominating
        dirs = [li for li in lights if li.kind == "directional"] or lights
        s = sum(np.asarray(li.vector) * li.intensity for li in dirs)
        if dirs is lights and dirs[0].kind == "point":
            s = sum(li.intensity * (np.asarray(li.vector) - p) for li in lights)
        s = np.broadcast_to(s, p.shape)
        s = s / np.maximum(np.linalg.norm(s, axis=-1, keepdims=True), 1e-12)
        return np.clip(np.sum(n * s, -1), 0, 1)
    raise ValueError(f"no reference for x_source {x_source!r}")


def _pass_detail(look, params, n, p, depth, camera) -> np.ndarray:
    src = look.detail_source
    if src == "constant":
        return np.full(depth.shape, params["c"])
    if src == "depth":
        z = np.maximum(depth, 1e-30)
        return np.clip(1 - np.log(z / params["z_min"]) / np.log(params["r"]), 0, 1)
    if src == "orientation":
        v = np.asarray(camera.eye)[None, None, :] - p
        v /= np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)
        return np.clip(np.abs(np.sum(n * v, -1)) ** params["r"], 0, 1)
    raise ValueError(f"no reference for detail_source {src!r}")


@signature("passes_shading")
def passes_shading(renders, *, light, rim: int = 1):
    """tonekit shade on another renderer's passes: x, D and colour against references
    recomputed here from the passes themselves (normal, depth, diffuse colour) and the
    scene's own light (``light``: the world direction toward the sun, as the passes'
    camera file gives it), not read from tonekit's shader."""
    sun = [Light.directional(tuple(light))]
    x_err, d_err, c_err = [], [], []
    for r in renders.values():
        gb = r.extra.get("gbuffer")
        if gb is None:
            continue  # the other renderer's own beauty pass
        frame, look = r.frame, r.settings.look
        cov = gb.coverage_or_default()
        n = gb.normal.astype(np.float64)
        length = np.linalg.norm(n, axis=-1)
        # pixels whose filtered normal is one surface's (an average across an occlusion edge
        # takes a neighbour's normal: tonekit.renderer.gbuffer.MIXED_NORMAL_LENGTH)
        one_surface = length / np.maximum(cov, 1e-6) >= MIXED_NORMAL_LENGTH
        inside = interior(cov >= 1.0, rim + 1) & one_surface
        n /= np.maximum(length[..., None], 1e-12)
        p = gb.world_positions(r.camera).astype(np.float64)
        depth = gb.depth[..., 0].astype(np.float64)
        x_ref = _pass_tone_x(look.x_source, n, p, sun)
        d_ref = _pass_detail(look, frame.info["params"], n, p, depth, r.camera)
        x_err.append(float(np.abs(frame.aovs["x"] - x_ref)[inside].max()))
        d_err.append(float(np.abs(frame.aovs["D"] - d_ref)[inside].max()))
        rgb, tone_a = sample_tone_reference(r.texture, frame.aovs["x"], frame.aovs["D"])
        if look.blend:
            rgb = rgb * gb.diffuse[..., :3]
        bg = np.asarray(look.background, np.float64)
        if look.alpha == "front" and bg[3] > 0:  # over an opaque background, in linear light
            a = (tone_a * cov)[..., None]
            rgb = rgb * a + srgb_to_linear(bg[:3]) * bg[3] * (1 - a)
            rgb = rgb / np.maximum(a + bg[3] * (1 - a), 1e-12)
        ref = linear_to_srgb(np.clip(rgb, 0, 1))
        # where the texture is (nearly) transparent its straight colour is undefined
        shown = inside & (tone_a > 0.05)
        c_err.append(float(np.percentile(np.abs(frame.color[..., :3] - ref)[shown], 99) * 255))
    return {
        "x_error_max": max(x_err),
        "d_error_max": max(d_err),
        "colour_p99_255": max(c_err),
        "renders_checked": float(len(x_err)),
    }


# ------------------------------------------------------------------ tonal art maps
def paper_darkness(frame) -> np.ndarray:
    """(H, W) darkness ``1 - luminance`` of the colour composited over white paper."""
    a = np.clip(frame.color[..., 3], 0.0, 1.0)
    return a * (1.0 - an.luminance(frame.color))


def tam_ink(frame, mask, ink_luma: float) -> np.ndarray:
    """Ink: pixels of ``mask`` whose luma over white paper is below ``ink_luma``."""
    a = frame.color[..., 3]
    y = an.luma(frame.color) * a + (1.0 - a)
    return mask & (y < ink_luma)


def _ink_kept(ink1, ink2, x1, x2, mask, min_change: float = 0.0) -> tuple[float, int]:
    """Of the ink of the first where the second is not lighter (``x2 <= x1``; with
    ``min_change`` > 0: where it got darker by at least that, ``x2 <= x1 - min_change``), the
    share that is ink in the second, and how many pixels that share is of."""
    base = ink1 & mask & ((x2 <= x1 - min_change) if min_change > 0 else (x2 <= x1))
    n = int(base.sum())
    if n == 0:  # no ink where the tone fell: nothing to keep (NaN fails every bound)
        return float("nan"), 0
    return float((base & ink2).sum() / n), n


def stay_put(f1, f2, *, rim: int, ink_luma: float, min_change: float = 0.0):
    """Marks stay put under a light change (same camera), pixel for pixel: (kept share,
    pixels measured)."""
    m = interior(coverage(f1) & coverage(f2), rim)
    return _ink_kept(
        tam_ink(f1, m, ink_luma),
        tam_ink(f2, m, ink_luma),
        f1.aovs["x"],
        f2.aovs["x"],
        m,
        min_change,
    )


def project(points: np.ndarray, camera, size: tuple[int, int]):
    """Pixel coordinates (col, row: pixel centres at integers) and view depth of world
    ``points`` (..., 3) in ``camera`` for an image of ``size`` = (width, height)."""
    w, h = size
    s, u, f = camera.basis()
    v = points - np.asarray(camera.eye)
    z = v @ f
    t = np.tan(np.radians(camera.fov) / 2.0)
    px = (v @ s) / np.clip(z * t * (w / h), 1e-12, None)
    py = (v @ u) / np.clip(z * t, 1e-12, None)
    return (px + 1.0) * 0.5 * w - 0.5, (1.0 - py) * 0.5 * h - 0.5, z


def orbit_kept(r1, r2, *, rim: int, ink_luma: float, depth_tol: float) -> tuple[float, float]:
    """Marks move with the surface under a camera orbit: each surface point of the first
    view (the depth AOV's), found in the second (projected with its camera, visible there:
    its depth within ``depth_tol`` of the second's depth AOV), is ink in both.

    The second's colour and x are resampled (bilinear) at the projected points. Returns
    (kept share, share of the first's model pixels compared)."""
    f1, f2 = r1.frame, r2.frame
    h, w = f1.aovs["depth"].shape
    m1 = interior(coverage(f1), rim)
    p = world_positions(f1, r1.camera)
    col, row, z = project(p, r2.camera, (w, h))
    mapx, mapy = col.astype(np.float32), row.astype(np.float32)

    def at(img, interp=cv2.INTER_LINEAR):
        return cv2.remap(
            np.ascontiguousarray(img, np.float32), mapx, mapy, interp,
            borderMode=cv2.BORDER_CONSTANT, borderValue=0.0,
        )  # fmt: skip

    inside2 = at(interior(coverage(f2), rim).astype(np.float32), cv2.INTER_NEAREST) > 0.5
    depth2 = at(f2.aovs["depth"], cv2.INTER_NEAREST)
    visible = m1 & inside2 & (np.abs(depth2 - z) <= depth_tol * np.abs(z))
    a2 = f2.color[..., 3]
    y2 = at(an.luma(f2.color) * a2 + (1.0 - a2))
    ink1 = tam_ink(f1, visible, ink_luma)
    ink2 = visible & (y2 < ink_luma)
    kept, _ = _ink_kept(ink1, ink2, f1.aovs["x"], at(f2.aovs["x"]), visible)
    return kept, float(visible.sum() / max(m1.sum(), 1))


def stroke_width(frame, mask, ink_luma: float, pct: float) -> float:
    """Stroke width in pixels at the ``pct`` percentile: ``2 d - 1`` at the ink's skeleton
    pixels inside ``mask``, d the distance transform of the ink (to the nearest paper)."""
    ink = tam_ink(frame, coverage(frame), ink_luma)
    dist = cv2.distanceTransform(ink.astype(np.uint8), cv2.DIST_L2, 5)
    skel = skeletonize(ink) & mask
    if not skel.any():  # no ink in the measured region: no stroke (NaN fails every bound)
        return float("nan")
    return float(np.percentile(2.0 * dist[skel] - 1.0, pct))


def texels_per_pixel_scale(rendered) -> float:
    """The look's pattern_scale (art-map texels per object unit), or its automatic value:
    a texel a pixel at the model's centre (the Look table's documented default)."""
    look = rendered.settings.look
    if look.pattern_scale is not None:
        return float(look.pattern_scale)
    cam = rendered.camera
    h = rendered.frame.aovs["depth"].shape[0]
    dist = float(np.dot(rendered.bounds.mean(axis=0) - np.asarray(cam.eye), cam.forward))
    return h / (2.0 * dist * np.tan(np.radians(cam.fov) / 2.0))


def dot_shapes(rendered, mask, ink_luma: float, radius: float, min_area: int):
    """Stipple dots inside ``mask``: ink blobs (8-connected, at least ``min_area`` pixels,
    not touching the mask's edge), each grown by a pixel to hold its antialiased fringe and
    weighted by its darkness over white, so that a dot of a few pixels still has a shape.

    Returns the median roundness (sqrt of the weighted covariance's eigenvalue ratio: 1 for
    a disc, ~0 for a streak), the median radius over the expected one (``radius`` art-map
    texels at the blob's pixels per texel, from its depth and the pattern scale; the
    radius of a disc is 2 sqrt of its covariance's eigenvalue, less the pixel's own 1/12),
    and the number of dots measured."""
    fr = rendered.frame
    cam = rendered.camera
    h = fr.aovs["depth"].shape[0]
    dark = paper_darkness(fr)
    lab = label(tam_ink(fr, coverage(fr), ink_luma), connectivity=2)
    grown = cv2.dilate(lab.astype(np.float32), np.ones((3, 3), np.uint8)).astype(np.int64)
    outside = set(np.unique(lab[~mask]).tolist())
    scale = texels_per_pixel_scale(rendered)
    focal = h / (2.0 * np.tan(np.radians(cam.fov) / 2.0))
    roundness, size = [], []
    for reg in regionprops(grown):
        if reg.label in outside or int((lab == reg.label)[reg.slice].sum()) < min_area:
            continue
        rr, cc = reg.coords[:, 0], reg.coords[:, 1]
        w = dark[rr, cc].astype(np.float64)
        if w.sum() <= 0:
            continue
        pts = np.stack([rr, cc], axis=1).astype(np.float64)
        mu = (w[:, None] * pts).sum(0) / w.sum()
        d = pts - mu
        cov = (w[:, None, None] * d[:, :, None] * d[:, None, :]).sum(0) / w.sum()
        lo, hi = np.clip(np.linalg.eigvalsh(cov) - 1.0 / 12.0, 1e-9, None)
        z = float(np.median(fr.aovs["depth"][rr, cc]))
        px_per_texel = focal / z / scale
        roundness.append(float(np.sqrt(lo / hi)))
        size.append(2.0 * float(np.sqrt(np.sqrt(lo * hi))) / (radius * px_per_texel))
    if len(roundness) < 3:  # no dots to measure (NaN fails every bound)
        return float("nan"), float("nan"), float(len(roundness))
    return float(np.median(roundness)), float(np.median(size)), float(len(roundness))


def tone_curve(rendered, mask, *, bins: int, min_pixels: int):
    """Mean darkness over white in ``bins`` equal x bins against the art map's own darkness
    there: each pixel's expectation is the (V, L) table of
    :meth:`tonekit.renderer.TonalArtMap.level_darkness` interpolated at the level position
    ``t = (1 - x)(L - 1)`` and the row position ``r = (1 - D)(V - 1)`` (the art map's
    sampling contract, linear in premultiplied colour as the darkness over white is).

    Returns (Spearman of bin x and bin darkness, largest |rendered - expected| over the
    bins, bins measured); NaN for the first two when the texture is not an art map.
    """
    fr = rendered.frame
    x, d = fr.aovs["x"], fr.aovs["D"]
    dark = paper_darkness(fr)
    edges = np.linspace(0.0, 1.0, bins + 1)
    idx = np.clip(np.digitize(x, edges) - 1, 0, bins - 1)
    tam = rendered.texture
    expected = None
    if hasattr(tam, "level_darkness"):
        table = tam.level_darkness()  # (V, L)
        v_count, l_count = table.shape
        t = (1.0 - np.clip(x, 0, 1)) * (l_count - 1)
        r = (1.0 - np.clip(d, 0, 1)) * (v_count - 1)
        k0, v0 = np.floor(t).astype(int), np.floor(r).astype(int)
        k1, v1 = np.minimum(k0 + 1, l_count - 1), np.minimum(v0 + 1, v_count - 1)
        at, ar = t - k0, r - v0
        row0 = table[v0, k0] * (1 - at) + table[v0, k1] * at
        row1 = table[v1, k0] * (1 - at) + table[v1, k1] * at
        expected = row0 * (1 - ar) + row1 * ar
    centres, means, errors = [], [], []
    for b in range(bins):
        sel = mask & (idx == b)
        if sel.sum() < min_pixels:
            continue
        centres.append(0.5 * (edges[b] + edges[b + 1]))
        means.append(float(dark[sel].mean()))
        if expected is not None:
            errors.append(abs(means[-1] - float(expected[sel].mean())))
    if len(centres) < 3:
        return float("nan"), float("nan"), float(len(centres))
    rho = an.spearman(
        np.asarray(centres, np.float32)[None, :], np.asarray(means, np.float32)[None, :]
    )
    err = max(errors) if errors else float("nan")
    return rho, err, float(len(centres))


@signature("tam_marks")
def tam_marks(
    renders,
    *,
    rim: int = 2,
    ink_luma: float = 0.5,
    stay_put_pairs: dict | None = None,
    stay_put_frames: list | None = None,
    min_change: float = 0.002,
    orbit_pairs: dict | None = None,
    depth_tol: float = 0.01,
    strokes: list | None = None,
    stroke_luma: float = 0.75,
    stroke_x: tuple = (0.0, 1.0),
    stroke_pct: float = 90.0,
    dots: dict | None = None,
    dot_x: tuple = (0.0, 1.0),
    min_facing: float = 0.8,
    min_dot_area: int = 2,
    tone: list | None = None,
    tone_bins: int = 16,
    tone_min_pixels: int = 50,
    tone_min_detail: float = 0.0,
):
    """Tonal art maps (issue 10): marks stay put, move with the surface, are marks, and
    reproduce the tone. Every group is optional and names the renders it measures.

    - ``stay_put_pairs = {A = B}``: B is A with the key light turned; ``stay_put_A`` is
      the share of A's ink (luma over white < ``ink_luma``, inside the coverage less a
      ``rim``) where B is not lighter (x_B <= x_A) that is still ink in B.
      ``stay_put_darker_A`` counts only the pixels whose tone fell by ``min_change`` or
      more: where x did not change (clamped in the shadow, or on the light's iso-line) every
      look keeps its ink, and a nested art map keeps it wherever the tone falls;
      ``stay_put_darker_pixels_A`` is how many ink pixels that share is of.
      ``stay_put_frames = [A]``: ``stay_put_darker`` between consecutive frames of an
      animation, ``stay_put_darker_min_A`` / ``stay_put_darker_mean_A`` over the pairs.
    - ``orbit_pairs = {A = B}``: B is A seen from an orbited camera; ``orbit_kept_A`` is
      the same share through the surface points (:func:`orbit_kept`), and
      ``orbit_compared_A`` the share of A's pixels visible in both.
    - ``strokes = [A]``: ``stroke_width_A``, the ``stroke_pct`` percentile of the stroke
      width in pixels where x lies in ``stroke_x`` (before the strokes cross and merge);
      a stroke is luma below ``stroke_luma``, its soft edge included (a stroke faded by the
      detail map would be measured by its core alone at ``ink_luma``).
    - ``dots = {A = dot_radius}``: ink blobs of A where x lies in ``dot_x`` and the surface
      faces the camera (view normal z >= ``min_facing``): ``dot_roundness_A`` (median
      minor/major axis), ``dot_size_A`` (median radius over ``dot_radius`` texels in
      pixels), ``dot_count_A``.
    - ``tone = [A]``: ``tone_rho_A`` (Spearman of the x bins' centres and mean darkness),
      ``tone_error_A`` (largest bin difference from the art map's darkness),
      ``tone_bins_A`` (bins with at least ``tone_min_pixels`` pixels where D >=
      ``tone_min_detail``).
    """
    out = {}
    opts = dict(rim=rim, ink_luma=ink_luma)
    for a, b in (stay_put_pairs or {}).items():
        f1, f2 = renders[a].frame, renders[b].frame
        out[f"stay_put_{a}"] = stay_put(f1, f2, **opts)[0]
        kept, n = stay_put(f1, f2, **opts, min_change=min_change)
        out[f"stay_put_darker_{a}"] = kept
        out[f"stay_put_darker_pixels_{a}"] = float(n)
    for a in stay_put_frames or []:
        fr = renders[a].frames
        pairs = [(fr[k], fr[k + 1]) for k in range(len(fr) - 1)]
        res = [stay_put(f1, f2, **opts, min_change=min_change) for f1, f2 in pairs]
        kept = [k for k, _ in res]
        out[f"stay_put_darker_min_{a}"] = float(min(kept))
        out[f"stay_put_darker_mean_{a}"] = float(np.mean(kept))
        out[f"stay_put_darker_pixels_min_{a}"] = float(min(n for _, n in res))
    for a, b in (orbit_pairs or {}).items():
        kept, compared = orbit_kept(
            renders[a], renders[b], rim=rim, ink_luma=ink_luma, depth_tol=depth_tol
        )
        out[f"orbit_kept_{a}"] = kept
        out[f"orbit_compared_{a}"] = compared
    for a in strokes or []:
        fr = renders[a].frame
        x = fr.aovs["x"]
        m = interior(coverage(fr), rim) & (x >= stroke_x[0]) & (x <= stroke_x[1])
        out[f"stroke_width_{a}"] = stroke_width(fr, m, stroke_luma, stroke_pct)
    for a, radius in (dots or {}).items():
        r = renders[a]
        fr = r.frame
        x = fr.aovs["x"]
        m = interior(coverage(fr), rim) & (x >= dot_x[0]) & (x <= dot_x[1])
        m &= fr.aovs["normal"][..., 2] >= min_facing
        roundness, size, count = dot_shapes(r, m, ink_luma, float(radius), min_dot_area)
        out[f"dot_roundness_{a}"] = roundness
        out[f"dot_size_{a}"] = size
        out[f"dot_count_{a}"] = count
    for a in tone or []:
        fr = renders[a].frame
        m = interior(coverage(fr), rim) & (fr.aovs["D"] >= tone_min_detail)
        rho, err, nbins = tone_curve(renders[a], m, bins=tone_bins, min_pixels=tone_min_pixels)
        out[f"tone_rho_{a}"] = rho
        out[f"tone_error_{a}"] = err
        out[f"tone_bins_{a}"] = nbins
    return out
