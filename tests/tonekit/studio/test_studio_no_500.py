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
_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=20),
    st.sampled_from(["cel", "hatching", "builtin:sphere", "../x", "/etc/passwd", "\ud800"]),
)
# Keys of the state's own tables, so the fuzz reaches the checks behind the first one.
_INNER = ["generator", "params", "seed", "size", "tam_levels", "levels", "x_source",
          "detail_source", "alpha", "samples", "outline", "kind", "direction", "position",
          "space", "eye", "fov", "near", "file"]  # fmt: skip
_values = st.recursive(
    _scalars,
    lambda kids: (
        st.lists(kids, max_size=4)
        | st.dictionaries(st.sampled_from(_INNER) | st.text(max_size=8), kids, max_size=4)
    ),
    max_leaves=12,
)
_KEYS = ["generator", "params", "size", "seed", "tam_levels", "preset", "model", "texture",
         "look", "lights", "camera", "target", "format", "summary", "overwrite"]  # fmt: skip
_bodies = st.dictionaries(st.sampled_from(_KEYS) | st.text(max_size=6), _values, max_size=6)
_ROUTES = ["/api/texture", "/api/texture/report", "/api/texture/download", "/api/look/render",
           "/api/export", "/api/presets/fuzz"]  # fmt: skip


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
@given(route=st.sampled_from(_ROUTES), body=_bodies)
def test_fuzzed_bodies_never_get_a_5xx(fuzz_client, route, body):
    # Small sizes keep each example cheap; the fuzz is about the checks, not the work.
    if isinstance(body.get("size"), list):
        body["size"] = body["size"][:2]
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
