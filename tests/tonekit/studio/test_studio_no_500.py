"""Never a 500: hostile values are 4xx with the documented ``{"error", "param", "value"}``.

NaN and infinities (which Python's JSON reads but cannot write back), nesting deep enough
for a RecursionError, lone surrogates (no UTF-8 for them), paths longer than a file name
may be, and a broken preset in the workspace; then a property-based fuzz of the API.
"""

from __future__ import annotations

import json
import os
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
JSON = {"Content-Type": "application/json"}


def refusal(r, status: int | None = None, param=...) -> dict:
    """The answer is a 4xx whose body is strict JSON (no NaN) of the documented form."""
    assert 400 <= r.status_code < 500, (r.status_code, r.text[:300])
    if status is not None:
        assert r.status_code == status, r.text[:300]
    body = json.loads(r.content.decode("utf-8"), parse_constant=_no_constant)
    assert isinstance(body["error"], str) and body["error"]
    assert "param" in body
    if param is not ...:
        assert body["param"] == param, body
    return body


def _no_constant(name):
    raise AssertionError(f"the answer holds {name}, which is not JSON")


def raw(client, path: str, text: str):
    return client.post(path, content=text.encode("utf-8", "surrogatepass"), headers=JSON)


# --------------------------------------------------------------- NaN, Infinity
@pytest.mark.parametrize("number", ["NaN", "Infinity", "-Infinity", "1e400"])
@pytest.mark.parametrize(
    ("path", "template", "param"),
    [
        ("/api/texture", '{{"generator": "cel", "seed": {}}}', "seed"),
        ("/api/texture", '{{"generator": "cel", "params": {{"softness": {}}}}}', "softness"),
        ("/api/texture", '{{"generator": "cel", "size": [{}, 8]}}', "size"),
        ("/api/look/render", '{{"camera": {{"fov": {}}}}}', "camera.fov"),
        ("/api/look/render", '{{"look": {{"samples": {}}}}}', "look.samples"),
        ("/api/presets/p", '{{"overwrite": {}}}', "overwrite"),
    ],
)
def test_non_finite_numbers_are_422_with_the_value_described(client, path, template, param, number):
    body = refusal(raw(client, path, template.format(number)), 422, param)
    described = {"NaN": "NaN", "Infinity": "Infinity", "-Infinity": "-Infinity", "1e400": "Inf"}
    assert described[number] in json.dumps(body["value"]), body


# ---------------------------------------------------------------------- nesting
@pytest.mark.parametrize("depth", [40, 3000, 100_000])
def test_deep_nesting_is_422(client, depth):
    text = '{"generator": "cel", "params": {"levels": ' + "[" * depth + "]" * depth + "}}"
    if len(text) > 250_000:
        text = '{"generator": "cel", "params": {"levels": ' + "[" * 120_000 + "}}"
    body = refusal(raw(client, "/api/texture", text), 422)
    assert "nest" in body["error"]


def test_deep_nesting_in_a_look_is_422(client):
    deep = {"a": 1}
    for _ in range(60):
        deep = {"a": deep}
    refusal(client.post("/api/look/render", json={"look": {"params": deep}}), 422)


# --------------------------------------------------------------- lone surrogates
@pytest.mark.parametrize(
    ("path", "text"),
    [
        ("/api/texture", '{"generator": "\\ud800"}'),
        ("/api/texture", '{"generator": "cel", "params": {"\\udfff": 1}}'),
        ("/api/texture", '{"\\ud800": 1}'),
        ("/api/look/render", '{"model": "models/\\ud800.obj"}'),
        ("/api/look/render", '{"preset": "\\ud800"}'),
        ("/api/look/render", '{"look": {"alpha": "\\ud800"}}'),
        ("/api/presets/p", '{"summary": "\\ud800"}'),
    ],
)
def test_lone_surrogates_are_422(client, path, text):
    body = refusal(raw(client, path, text), 422)
    assert "\ud800" not in body["error"] and "\udfff" not in body["error"]


def test_a_surrogate_in_the_url_is_4xx(client):
    refusal(client.get("/api/presets/%ED%A0%80"))
    refusal(client.get("/exports/0123456789abcdef01234567/%ED%A0%80"))


# ----------------------------------------------------------------- long paths
@pytest.mark.parametrize("n", [255, 256, 511, 512, 4096])
def test_long_paths_are_4xx(client, n):
    name = "a" * (n - 4) + ".obj"
    refusal(client.post("/api/look/render", json={"model": name}))
    refusal(client.post("/api/look/render", json={"model": f"m/{name}"}))
    refusal(client.get(f"/exports/0123456789abcdef01234567/{name}"))
    refusal(client.get(f"/api/presets/{'p' * n}"))


# -------------------------------------------------------- a bad preset in the list
GOOD = '[preset]\nsummary = "fine"\n[texture]\ngenerator = "cel"\n'
BAD_PRESETS = {
    "not_utf8": b"\xff\xfe[preset]\n",
    "deep": b"x = " + b"[" * 5000 + b"]" * 5000 + b"\n",
    "deep_tables": b"x = " + b"{a = " * 3000 + b"1" + b"}" * 3000 + b"\n",
    "binary": os.urandom(512),
    "huge_summary": b'[preset]\nsummary = "' + b"x" * 3_000_000 + b'"\n',
}


def test_one_bad_preset_does_not_take_the_list_down(client, workspace):
    folder = workspace / "presets"
    folder.mkdir()
    for name, data in BAD_PRESETS.items():
        (folder / f"{name}.toml").write_bytes(data)
    (folder / "loop.toml").symlink_to(folder / "loop.toml")  # a link to itself
    (folder / "good.toml").write_text(GOOD)
    r = client.get("/api/presets")
    assert r.status_code == 200, r.text[:300]
    rows = {row["name"]: row for row in r.json() if row["source"] == "workspace"}
    assert rows["good"]["summary"] == "fine" and "error" not in rows["good"]
    for name in BAD_PRESETS:
        assert isinstance(rows[name]["error"], str) and rows[name]["error"], name
        assert len(rows[name]["error"]) < 2000
        refusal(client.get(f"/api/presets/{name}"), 422)  # and opening it is a 422, named
    assert "loop" not in rows or rows["loop"].get("error")


# ------------------------------------------------------------------- the fuzz
# Values that hostile requests send, mixed with valid ones so that a body gets past its
# first checks (a random key would be refused before anything else is looked at).
_hostile = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.sampled_from(["\ud800", "../x", "/etc/passwd", "a" * 300, "builtin:sphere", "cel"]),
)
_any = st.recursive(
    _hostile,
    lambda kids: (
        st.lists(kids, max_size=3) | st.dictionaries(st.text(max_size=6), kids, max_size=3)
    ),
    max_leaves=8,
)
_generator = st.sampled_from(["cel", "gradient", "xtoon_lod", "hatching"]) | _any
_size = st.lists(st.integers(min_value=1, max_value=48), min_size=2, max_size=2) | _any
_params = st.dictionaries(
    st.sampled_from(["levels", "softness", "wrap", "tint", "shadow", "x_min"])
    | st.text(max_size=4),
    _any,
    max_size=3,
)
_texture_body = st.fixed_dictionaries(
    {"generator": _generator},
    optional={"params": _params, "size": _size, "seed": _any, "tam_levels": _any},
)
_look = st.dictionaries(
    st.sampled_from(
        [
            "x_source",
            "detail_source",
            "alpha",
            "samples",
            "params",
            "outline",
            "blend",
            "pattern_space",
        ]
    ),  # fmt: skip
    _any | st.sampled_from(["lambert", "depth", "front", "naive", "object"]),
    max_size=3,
)
_light = st.dictionaries(
    st.sampled_from(["kind", "direction", "position", "space", "intensity"]), _any, max_size=4
)
_state_body = st.fixed_dictionaries(
    {},
    optional={
        "preset": st.sampled_from(["default", "hologram", "shipped:classic_toon"]) | _any,
        "model": st.sampled_from(["builtin:sphere", "builtin:plane"]) | _any,
        "texture": st.fixed_dictionaries({}, optional={"generator": _generator, "size": _size,
                                                       "seed": _any, "params": _params}),
        "look": _look,
        "lights": st.lists(_light, max_size=2) | _any,
        "size": _size,
        "camera": st.dictionaries(st.sampled_from(["eye", "target", "fov", "near"]), _any),
        "target": st.sampled_from(["glsl", "threejs"]) | _any,
        "summary": _any,
        "overwrite": _any,
    },
)  # fmt: skip
_ROUTES = {
    "/api/texture": _texture_body,
    "/api/texture/report": _texture_body,
    "/api/texture/download": _texture_body,
    "/api/look/render": _state_body,
    "/api/export": _state_body,
    "/api/presets/fuzz": _state_body,
}
_requests = st.sampled_from(sorted(_ROUTES)).flatmap(
    lambda route: st.tuples(st.just(route), _ROUTES[route])
)


@pytest.fixture(scope="module")
def fuzz_client(tmp_path_factory):
    from tonekit.studio.app import create_app

    ws = tmp_path_factory.mktemp("fuzz_ws")
    with TestClient(create_app(ws, texture_workers=2), base_url="http://127.0.0.1") as c:
        yield c


@settings(
    max_examples=300,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(request=_requests)
def test_fuzzed_bodies_never_get_a_5xx(fuzz_client, request):
    route, body = request
    if route in ("/api/look/render", "/api/export") and not isinstance(body.get("size"), list):
        body["size"] = [16, 16]  # small views keep each example cheap
    text = json.dumps(body, allow_nan=True)
    r = raw(fuzz_client, route, text)
    if r.status_code >= 400:
        refusal(r)
    else:
        assert r.status_code in (200, 201), r.status_code


@settings(max_examples=80, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])  # fmt: skip
@given(name=st.text(min_size=1, max_size=300))
def test_fuzzed_preset_names_never_get_a_5xx(fuzz_client, name):
    from urllib.parse import quote

    path = quote(name.encode("utf-8", "surrogatepass"), safe="")
    for r in (
        fuzz_client.get(f"/api/presets/{path}"),
        fuzz_client.get(f"/exports/0123456789abcdef01234567/{path}"),
    ):
        assert r.status_code < 500, (name, r.status_code, r.text[:200])


def test_a_file_name_that_is_not_utf8_does_not_break_the_lists(client, workspace):
    (workspace / "presets").mkdir()
    (workspace / os.fsdecode(b"\xffbad.obj")).write_text("v 0 0 0\n")
    (workspace / "presets" / os.fsdecode(b"a\xff.toml")).write_text(GOOD)
    (workspace / "ok.obj").write_text("v 0 0 0\n")
    r = client.get("/api/models")
    assert r.status_code == 200, r.text[:300]
    assert "ok.obj" in r.json()["workspace"]
    assert client.get("/api/presets").status_code == 200
