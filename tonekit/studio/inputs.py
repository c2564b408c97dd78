"""Request bodies checked and turned into tonekit's own arguments, or refused by field.

Every rule about a value belongs to tonekit (the generator registry, the preset schema, the
Look table, the memory budget); this module only says which request field a value came from,
so that an error names it (``{"error": ..., "param": "levels"}``), and adds the studio's
own caps (body size, pixel counts). Nothing in a request is evaluated: bodies are parsed as
JSON, values are checked by type, and names are looked up in tables.
"""

from __future__ import annotations

import json
import math
import numbers
import re
from dataclasses import dataclass
from typing import Any

from tonekit import generators
from tonekit.camera_options import FRAMING, check_camera
from tonekit.generators import ParameterError
from tonekit.renderer.sources import MAX_LIGHTS  # a request sends at most as many lights
from tonekit.schema import unknown

from .errors import NO_VALUE, ApiError, NonFinite, bad, not_found, safe_text, too_large

#: Largest texture the studio makes (previews and downloads): 4 Mpx, 16 times the default.
MAX_TEXTURE_PIXELS = 2048 * 2048
#: Largest render of a view: 4 Mpx.
MAX_RENDER_PIXELS = 2048 * 2048
#: Largest seed (numpy takes any non-negative int; JSON can send a thousand digits).
MAX_SEED = 2**32 - 1
#: Deepest nesting of a request body (objects and arrays): a state is 4 deep; deeper is
#: refused before anything reads it (Python's JSON reader and every walk over it recurse).
MAX_JSON_DEPTH = 32
#: Texture size when a request gives none: the CLI's default (``--size 256x128``).
DEFAULT_TEXTURE_SIZE = (256, 128)
#: Keys of a look request (see :func:`look_request`).
LOOK_KEYS = ("preset", "texture", "look", "lights", "model")
#: Keys of the ``texture`` table of a look request -> the preset key each sets.
TEXTURE_KEYS = {
    "generator": "texture.generator",
    "params": "texture.params",
    "seed": "texture.seed",
    "size": "texture.shape",
    "tam_levels": "texture.tam_levels",
    "detail_rows": "texture.detail_rows",
    "frames": "texture.frames",
}

_PRESET_KEY = re.compile(r"(?:^|: )((?:preset|texture|look|lights|animation)[A-Za-z0-9_.\[\]]*): ")
_PARAM_PREFIX = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[\d+\])?: ")


def _float(text: str):
    value = float(text)
    return value if math.isfinite(value) else NonFinite(text)  # 1e400: no float for it


def parse_body(raw: bytes) -> dict[str, Any]:
    """The JSON object of a request body (422 ``body`` when it is not one).

    ``NaN``, ``Infinity`` and numbers too large for a float are read as
    :class:`~tonekit.studio.errors.NonFinite` (refused by whatever field they are sent for,
    named); nesting deeper than :data:`MAX_JSON_DEPTH` and strings with lone surrogates
    are refused here (:func:`check_tree`).
    """
    try:
        data = json.loads(raw or b"{}", parse_constant=NonFinite, parse_float=_float)
    except RecursionError:
        raise _too_deep() from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise bad("body", f"body: invalid JSON: {exc}") from None
    if not isinstance(data, dict):
        raise bad("body", f"body: expected a JSON object, got {type(data).__name__}")
    check_tree(data)
    return data


def _too_deep() -> ApiError:
    return bad(
        "body",
        f"body: JSON nested deeper than {MAX_JSON_DEPTH} levels (objects and arrays)",
        f"a value nested more than {MAX_JSON_DEPTH} deep",
    )


def _path(parts: tuple) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def check_tree(data) -> None:
    """422 for a body nested deeper than :data:`MAX_JSON_DEPTH`, or holding a string (a
    key or a value) with a lone surrogate: no UTF-8 for it, so no file name, message or
    answer can carry it. Iterative: the depth it checks is not limited by the stack."""
    stack = [(data, (), 0)]
    while stack:
        value, parts, depth = stack.pop()
        if isinstance(value, dict | list):
            if depth >= MAX_JSON_DEPTH:
                raise _too_deep()
            items = value.items() if isinstance(value, dict) else enumerate(value)
            for key, item in items:
                if isinstance(key, str) and safe_text(key) != key:
                    name = _path(parts) or "body"
                    raise bad(name, f"{name}: a key is not valid Unicode (a lone surrogate)", key)
                stack.append((item, (*parts, key), depth + 1))
        elif isinstance(value, str) and safe_text(value) != value:
            name = _path(parts)
            raise bad(name, f"{name}: not valid Unicode (a lone surrogate)", value)


def check_keys(body: dict, allowed, *, where: str = "") -> None:
    """422 for a key of ``body`` not in ``allowed``, with the closest valid one."""
    for key in body:
        if key not in allowed:
            name = f"{where}{key}"
            raise bad(name, f"{name}: " + unknown("key", key, allowed))


def _is_int(value) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def size(value, *, param: str = "size", default=None, max_pixels: int) -> tuple[int, int]:
    """``[width, height]``: positive integers (422), at most ``max_pixels`` pixels (413)."""
    if value is None and default is not None:
        return default
    if (
        not isinstance(value, list | tuple)
        or len(value) != 2
        or not all(_is_int(v) and v >= 1 for v in value)
    ):
        raise bad(param, f"{param}: expected [width, height], integers >= 1, got {value!r}", value)
    w, h = int(value[0]), int(value[1])
    if w * h > max_pixels:
        raise too_large(
            param,
            f"{param}: {w}x{h} is {w * h} pixels, over the studio's limit of {max_pixels}",
            value,
        )
    return w, h


def seed(value, *, param: str = "seed") -> int:
    """A seed: an integer in [0, :data:`MAX_SEED`] (422 otherwise); absent = 0."""
    if value is None:
        return 0
    if not _is_int(value) or not 0 <= value <= MAX_SEED:
        raise bad(param, f"{param}: expected an integer in [0, {MAX_SEED}], got {value!r}", value)
    return int(value)


def generator(name, *, param: str = "generator"):
    """The registered generator ``name`` (404 with the closest name; 422 if not a string)."""
    if not isinstance(name, str):
        raise bad(param, f"{param}: expected a generator name, got {name!r}", name)
    if name not in generators.names():
        raise not_found(param, f"{param}: " + unknown("generator", name, generators.names()), name)
    return generators.get(name)


def parameter_error(exc: Exception, *, sent: dict, prefix: str = "") -> ApiError:
    """422 for a :class:`tonekit.generators.ParameterError` raised while making a texture.

    Its message starts with the parameter's name (``levels: expected ...``): that is the
    field; the value is echoed from ``sent`` when the request had it.
    """
    text = str(exc)
    name = getattr(exc, "name", None)  # a ParamError knows it; a message names it first
    if name is None:
        m = _PARAM_PREFIX.match(text)
        name = m.group(1) if m else None
    value = sent.get(name, NO_VALUE) if name else NO_VALUE
    return bad(f"{prefix}{name}" if name else None, text, value)


def generator_params(gen, params, *, tam: bool, param: str = "params") -> dict:
    """``params`` checked one by one against the generator's schema (its TAM's with ``tam``).

    Each value goes through the registry's own :class:`~tonekit.core.params.Param`; an
    unknown name or a bad value is a 422 naming that parameter and echoing the value.
    """
    if params is None:
        params = {}
    if not isinstance(params, dict):
        raise bad(param, f"{param}: expected an object of parameter values, got {params!r}", params)
    schema = gen.tam if tam else gen
    out = {}
    for key, value in params.items():
        p = _param(schema, key, value)
        out[key] = p.check(value, where=key, error=refusal(value))
    return out


def refusal(value):
    """``error(name, reason)`` for a parameter check (:meth:`Param.check`): the 422 naming
    the parameter and echoing ``value``."""
    return lambda name, reason: bad(name, f"{name}: {reason}", value)


def _param(schema, key, value):
    """The registry's :class:`~tonekit.core.params.Param` ``key`` of ``schema`` (422 when
    unknown, with the closest name)."""
    try:
        return schema.param(key)
    except ParameterError as exc:
        raise bad(key, str(exc), value) from None


@dataclass(frozen=True)
class TextureRequest:
    """A texture to make: ``generator`` (a :class:`tonekit.generators.Generator`), its validated
    ``params`` (its TAM's when ``tam_levels`` is set), ``size`` (width, height), ``seed``,
    and ``tam_levels`` (None: the tone texture; L: the tonal art map of L levels)."""

    generator: Any
    params: dict
    size: tuple[int, int]
    seed: int
    tam_levels: int | None = None

    @property
    def shape(self) -> tuple[int, int]:
        return self.size[1], self.size[0]

    def key(self) -> str:
        """A canonical text of the request (cache key)."""
        return json.dumps(
            [self.generator.name, self.params, self.size, self.seed, self.tam_levels],
            sort_keys=True,
            default=list,
        )


#: Keys of ``POST /api/texture`` (and its report and download).
TEXTURE_REQUEST_KEYS = ("generator", "params", "size", "seed", "tam_levels")


def texture_request(body: dict, *, extra=()) -> TextureRequest:
    """The :class:`TextureRequest` of a body ``{generator, params, size, seed, tam_levels}``."""
    check_keys(body, (*TEXTURE_REQUEST_KEYS, *extra))
    gen = generator(body.get("generator"))
    levels = body.get("tam_levels")
    if levels is not None:
        if gen.tam is None:
            raise bad(
                "tam_levels",
                f"tam_levels: generator {gen.name!r} makes no tonal art map (generators with "
                f"one: {', '.join(generators.tam_names())})",
                levels,
            )
        levels = generators.TAM_LEVELS.check(levels, where="tam_levels", error=refusal(levels))
    params = generator_params(gen, body.get("params"), tam=levels is not None)
    wh = size(body.get("size"), default=DEFAULT_TEXTURE_SIZE, max_pixels=MAX_TEXTURE_PIXELS)
    return TextureRequest(gen, params, wh, seed(body.get("seed")), levels)


# ------------------------------------------------------------------ look requests
def look_changes(body: dict) -> tuple[dict, dict]:
    """(:meth:`Preset.override` changes, {preset key: the value the request sent}).

    A request sends the studio's whole state, so each table it sends *replaces* the
    preset's: ``look`` replaces every Look field (a field left out takes its default),
    ``texture.params`` every parameter, ``lights`` the lights. The second dict lets an
    error from the preset echo the value as the request sent it.
    """
    changes: dict = {}
    sent: dict = {}
    tex = body.get("texture")
    if tex is not None:
        if not isinstance(tex, dict):
            raise bad("texture", f"texture: expected an object, got {tex!r}", tex)
        check_keys(tex, TEXTURE_KEYS, where="texture.")
        if "generator" in tex:
            changes["texture.file"] = {}  # a generated texture replaces the preset's file
            changes["texture.params"] = {}  # another generator's parameters do not carry over
        for key, target in TEXTURE_KEYS.items():
            if key not in tex:
                continue
            value = tex[key]
            sent[target] = value
            if key == "generator":
                changes[target] = generator(value, param="texture.generator").name
            elif key == "size":
                w, h = size(value, param="texture.size", max_pixels=MAX_TEXTURE_PIXELS)
                changes[target] = [h, w]
            elif key == "seed":
                changes[target] = seed(value, param="texture.seed")
            elif key == "params":
                if not isinstance(value, dict):
                    raise bad(
                        "texture.params", f"texture.params: expected an object, got {value!r}"
                    )
                changes["texture.params"] = {}
                for name, v in value.items():
                    changes[f"texture.params.{name}"] = v
                    sent[f"texture.params.{name}"] = v
            else:
                changes[target] = value
    look = body.get("look")
    if look is not None:
        if not isinstance(look, dict):
            raise bad("look", f"look: expected an object of Look fields, got {look!r}", look)
        changes["look"] = {}  # every field: the one the request sends, or its default
        for name, v in look.items():
            # "look" was cleared just above, so a table value (params, outline) is set
            # whole, not merged into the preset's.
            changes[f"look.{name}"] = v
            sent[f"look.{name}"] = v
            if isinstance(v, dict):
                for k, vv in v.items():
                    sent[f"look.{name}.{k}"] = vv
    lights = body.get("lights")
    if lights is not None:
        if not isinstance(lights, list) or not all(isinstance(li, dict) for li in lights):
            raise bad("lights", f"lights: expected a list of light tables, got {lights!r}", lights)
        if len(lights) > MAX_LIGHTS:
            raise too_large("lights", f"lights: at most {MAX_LIGHTS} lights, got {len(lights)}")
        changes["lights"] = lights
    return changes, sent


def preset_error(exc, *, sent: dict) -> ApiError:
    """422 for a :class:`~tonekit.presets.PresetError` from overriding a preset: the field is
    its key (``look.alpha``, ``texture.params.levels``), the value echoed when sent."""
    key = getattr(exc, "key", None)
    reason = exc.reason
    if key is None:  # the message still names it: "FILE: texture.frames: reason"
        m = _PRESET_KEY.search(str(exc))
        if m is None:
            return bad(None, str(exc))
        key, reason = m.group(1), str(exc)[m.end() :]
    value = sent.get(key, NO_VALUE)
    return bad(key, reason if reason.startswith(key) else f"{key}: {reason}", value)


#: Camera fields a request may send: the camera table's (:mod:`tonekit.camera_options`), as
#: ``tonekit.scene.frame_camera`` takes them, but ``view`` (a request sends its camera).
CAMERA_KEYS = tuple(name for name in FRAMING if name != "view")


def camera_options(value) -> dict:
    """The ``camera`` of a request -> :func:`tonekit.scene.load_scene`'s camera options,
    each checked by the camera table (422 naming ``camera.KEY``, the value echoed).

    ``{eye, target, up, fov, near, far}`` (world space, ``fov`` vertical in degrees), any
    subset; absent = the model framed as ``tonekit render`` frames it.
    """
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise bad(
            "camera", f"camera: expected an object {{eye, target, up, fov}}, got {value!r}", value
        )

    def refused(name: str, reason: str) -> ApiError:
        key = name.split("[")[0]  # eye[2] -> eye
        return bad(f"camera.{key}", f"camera.{name}: {reason}", value.get(key, NO_VALUE))

    return check_camera(value, names=CAMERA_KEYS, error=refused)
