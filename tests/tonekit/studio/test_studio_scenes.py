"""Scenes in the studio: open a scene file of the workspace, list its objects, edit one's
look, render the scene, save it back; every path it names stays in the workspace.

The renders are compared with tonekit's own render of the same scene file (loaded with
:mod:`tonekit.scenes`, drawn by a :class:`tonekit.renderer.Renderer` here), so what the
studio shows is what ``tonekit render SCENE.toml`` writes.
"""

from __future__ import annotations

import io
import json
import os
from urllib.parse import quote

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image
from tonekit.renderer import Renderer

from tonekit.scenes import SceneFile, load_scene_file
from tonekit.studio.textures import png_bytes

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
JSON = {"Content-Type": "application/json"}
SIZE = [96, 72]
SCENE = """\
# a ball over a ground, seen from above and the front
[scene]
summary = "a ball on a ground"

[camera]
eye = [0.0, 3.2, 3.6]
target = [0.0, 0.4, 0.0]

[render]
size = [96, 72]
samples = 1

[[objects]]
name = "ball"
model = "builtin:sphere"
preset = "classic_toon"
translate = [0.0, 1.0, 0.0]
scale = 0.6

[objects.look]
samples = 1

[[objects]]
name = "ground"
model = "models/ground.obj"
preset = "presets/ground.toml"
rotate_deg = [-90.0, 0.0, 0.0]
scale = 2.0

[[lights]]
direction = [-0.4, 1.0, 0.3]
shadows = true
"""
GROUND = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n"
GROUND_PRESET = """\
[preset]
summary = "a grey cel ground"
[texture]
generator = "cel"
shape = [16, 128]
[texture.params]
levels = 2
shadow = [0.3, 0.25, 0.2]
light = [0.85, 0.8, 0.65]
[look]
x_source = "lambert"
samples = 1
"""


@pytest.fixture
def scene_ws(workspace):
    """The workspace with ``scenes/two.toml`` (a ball and a ground of the workspace's own
    model and preset), a saved preset and the studio's folder (neither is a scene)."""
    (workspace / "scenes" / "models").mkdir(parents=True)
    (workspace / "scenes" / "presets").mkdir()
    (workspace / "scenes" / "two.toml").write_text(SCENE)
    (workspace / "scenes" / "models" / "ground.obj").write_text(GROUND)
    (workspace / "scenes" / "presets" / "ground.toml").write_text(GROUND_PRESET)
    (workspace / "presets").mkdir()
    (workspace / "presets" / "mine.toml").write_text(GROUND_PRESET)
    (workspace / ".studio").mkdir()
    (workspace / ".studio" / "x.toml").write_text(SCENE)
    return workspace


def decode(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"), dtype=np.float64)


def tonekit_render(spec: SceneFile, size) -> np.ndarray:
    """tonekit's own render of ``spec`` at ``size``, as the studio's PNG encodes it."""
    loaded = spec.load(size=tuple(size))
    renderer = Renderer(size=tuple(size))
    try:
        return decode(png_bytes(loaded.render(renderer).color))
    finally:
        renderer.release()


def refusal(r, status: int, param=...) -> dict:
    """A 4xx of the documented form ``{"error", "param"[, "value"]}``, strict JSON."""
    assert r.status_code == status, (r.status_code, r.text[:400])
    body = json.loads(r.content.decode("utf-8"))
    assert isinstance(body["error"], str) and body["error"]
    assert "param" in body
    if param is not ...:
        assert body["param"] == param, body
    return body


# ------------------------------------------------------------------------ list, open
def test_the_scene_files_of_the_workspace_are_listed(client, scene_ws):
    listed = client.get("/api/scenes").json()["scenes"]
    # scenes/presets/ground.toml is a preset file too: the list is every TOML file outside
    # the saved presets and the studio's folder; opening a non-scene says why (422)
    assert "scenes/two.toml" in listed
    assert not any(p.startswith(("presets/", ".studio/")) for p in listed), listed


def test_opening_a_scene_lists_its_objects_with_their_looks(client, scene_ws):
    r = client.get("/api/scenes/scenes/two.toml")
    assert r.status_code == 200, r.text
    d = r.json()
    assert d["path"] == "scenes/two.toml"
    assert d["summary"] == "a ball on a ground"
    assert d["size"] == SIZE
    assert d["toml"] == SCENE
    assert [o["name"] for o in d["objects"]] == ["ball", "ground"]
    ball, ground = d["objects"]
    assert ball["preset"] == "classic_toon" and ground["preset"] == "presets/ground.toml"
    assert ground["model"] == "models/ground.obj"
    spec = load_scene_file(scene_ws / "scenes" / "two.toml")
    # the look the editor shows: every field of the object's look, as tonekit reads it
    assert ball["look"] == json.loads(json.dumps(spec.objects[0].preset.to_dict()["look"]))
    assert ball["own"] == {"samples": 1}
    assert ball["preset_look"]["samples"] == 4  # classic_toon's own, under the override
    assert set(ball["look"]) >= {"x_source", "detail_source", "alpha", "samples"}


def test_a_preset_file_is_not_a_scene_and_opening_it_says_why(client, scene_ws):
    body = refusal(client.get("/api/scenes/scenes/presets/ground.toml"), 422)
    assert body["param"] in ("path", "objects", "preset"), body


# ------------------------------------------------------------------------ render
def test_the_scene_render_is_tonekits_render_of_the_file(client, scene_ws):
    r = client.post("/api/scenes/render", json={"path": "scenes/two.toml"})
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "image/png"
    image = decode(r.content)
    assert image.shape[:2] == (SIZE[1], SIZE[0])
    want = tonekit_render(load_scene_file(scene_ws / "scenes" / "two.toml"), SIZE)
    assert np.abs(image - want).max() <= 1.0
    # the scene is drawn (the ball and the ground are not the background), with its shadow:
    # the same scene with shadows off differs
    assert (np.abs(image[..., :3] - 255.0).sum(axis=-1) > 30).mean() > 0.2
    spec = load_scene_file(scene_ws / "scenes" / "two.toml")
    no_shadows = tonekit_render(spec.override({"lights": [{"direction": [-0.4, 1.0, 0.3]}]}), SIZE)
    assert np.abs(image - no_shadows).max() > 40


def test_an_edited_look_is_rendered_as_tonekit_renders_the_edited_file(client, scene_ws):
    edit = {"ground": {"x_source": "half_lambert", "detail_source": "depth"}}
    r = client.post(
        "/api/scenes/render", json={"path": "scenes/two.toml", "looks": edit, "size": [80, 60]}
    )
    assert r.status_code == 200, r.text
    image = decode(r.content)
    spec = load_scene_file(scene_ws / "scenes" / "two.toml")
    changes = {"objects": [dict(spec.to_data()["objects"][0]), dict(spec.to_data()["objects"][1])]}
    changes["objects"][1]["look"] = edit["ground"]
    want = tonekit_render(spec.override(changes), [80, 60])
    assert np.abs(image - want).max() <= 1.0
    before = tonekit_render(spec, [80, 60])
    assert np.abs(image - before).max() > 20, "the edit changed nothing"
    # the file itself is not touched by a render
    assert (scene_ws / "scenes" / "two.toml").read_text() == SCENE


# --------------------------------------------------------------------- 3D view
@pytest.fixture
def three():
    """three.js in tonekit's cache (installed with npm on first use, as the studio does)."""
    from tonekit.three_cache import ThreeError, three_dir

    try:
        return three_dir()
    except ThreeError as exc:  # no npm on this machine
        pytest.skip(f"three.js cannot be installed: {exc}")


def test_the_3d_view_of_a_scene_is_its_three_js_export(client, scene_ws, three):
    body = {"path": "scenes/two.toml", "looks": {"ball": {"alpha": "front"}}, "size": [64, 48]}
    r = client.post("/api/scenes/export", json=body)
    assert r.status_code == 200, r.text
    data = r.json()
    assert data["url"] == f"/exports/{data['key']}/index.html?interactive=1"
    assert data["warnings"] == []
    page = client.get(data["url"])
    assert page.status_code == 200 and '"three": "/three/build/three.module.js"' in page.text
    look = client.get(f"/exports/{data['key']}/look.json").json()
    # every object with its own part (look), the edit applied, the shadow pass of the plan
    assert look["kind"] == "scene"
    assert [o["name"] for o in look["objects"]] == ["ball", "ground"]
    assert look["parts"]["ball"]["look"]["alpha"] == "front"
    assert "shadow0" in {p["name"] for p in look["plan"]["passes"]}  # the key light's
    assert client.get(f"/exports/{data['key']}/scene.json").json()["size"] == [64, 48]
    # the same scene and edits: the same folder; another edit: another
    assert client.post("/api/scenes/export", json=body).json() == data
    other = {**body, "looks": {"ball": {"alpha": "opaque"}}}
    assert client.post("/api/scenes/export", json=other).json()["key"] != data["key"]
    # refused as the render is
    refusal(client.post("/api/scenes/export", json={"path": "../x.toml"}), 403, "path")
    bad = {"path": "scenes/two.toml", "looks": {"ball": {"alpha": "x"}}}
    refusal(client.post("/api/scenes/export", json=bad), 422, "looks.ball.alpha")


# -------------------------------------------------------------------------- save
def test_saving_writes_the_edits_back_and_the_file_loads_as_edited(client, scene_ws):
    edits = {
        "ball": {"alpha": "front", "samples": None},  # null: back to the preset's own
        "ground": {"x_source": "half_lambert", "samples": 1},  # samples: the preset's value
    }
    r = client.post("/api/scenes/save", json={"path": "scenes/two.toml", "looks": edits})
    assert r.status_code == 200, r.text
    assert r.json()["path"] == "scenes/two.toml"
    path = scene_ws / "scenes" / "two.toml"
    assert r.json()["toml"] == path.read_text()
    saved = load_scene_file(path, root=scene_ws)
    raw = saved.to_data()["objects"]
    # only what differs from each object's preset is written
    assert raw[0]["look"] == {"alpha": "front"}
    assert raw[1]["look"] == {"x_source": "half_lambert"}
    assert saved.objects[0].preset.to_dict()["look"]["alpha"] == "front"
    assert saved.objects[1].preset.to_dict()["look"]["x_source"] == "half_lambert"
    # the rest of the scene is as it was
    before = SceneFile.from_text(SCENE, path=path).to_data()
    for key in ("camera", "render", "lights", "scene"):
        assert saved.to_data()[key] == before[key]
    assert [k for k in raw[1] if k != "look"] == [k for k in before["objects"][1] if k != "look"]
    # atomic: nothing but the file is left beside it
    assert sorted(p.name for p in path.parent.iterdir()) == ["models", "presets", "two.toml"]
    # and the studio opens what it saved
    d = client.get("/api/scenes/scenes/two.toml").json()
    assert d["objects"][0]["own"] == {"alpha": "front"}


def test_saving_as_another_file_refuses_to_replace_one_unless_asked(client, scene_ws):
    body = {"path": "scenes/two.toml", "looks": {"ball": {"alpha": "front"}}}
    r = client.post("/api/scenes/save", json={**body, "to": "scenes/copy.toml"})
    assert r.status_code == 200, r.text
    copy = scene_ws / "scenes" / "copy.toml"
    assert load_scene_file(copy, root=scene_ws).objects[0].preset.look().alpha == "front"
    assert (scene_ws / "scenes" / "two.toml").read_text() == SCENE  # the source unchanged
    refusal(client.post("/api/scenes/save", json={**body, "to": "scenes/copy.toml"}), 409, "to")
    again = {**body, "to": "scenes/copy.toml", "overwrite": True}
    assert client.post("/api/scenes/save", json=again).status_code == 200


def test_a_copy_whose_paths_would_not_resolve_is_not_written(client, scene_ws):
    # models/ground.obj is relative to the scene file: from the workspace root it is missing
    r = client.post("/api/scenes/save", json={"path": "scenes/two.toml", "to": "elsewhere.toml"})
    body = refusal(r, 422, "to")
    assert "would not load" in body["error"]
    assert not (scene_ws / "elsewhere.toml").exists()


# -------------------------------------------------------------- hostile requests
@pytest.mark.parametrize(
    ("path", "status"),
    [
        ("../outside.toml", 403),
        ("/etc/passwd.toml", 403),
        ("scenes/../../outside.toml", 403),
        ("scenes\\two.toml", 403),
        (".studio/x.toml", 403),
        ("scenes/missing.toml", 404),
        ("scenes/models/ground.obj", 422),
        (5, 422),
        (None, 422),
    ],
)
def test_bad_scene_paths_are_refused_by_status(client, scene_ws, path, status):
    for r in (
        client.post("/api/scenes/render", json={"path": path}),
        client.post("/api/scenes/save", json={"path": path}),
    ):
        refusal(r, status, "path")
    if isinstance(path, str):  # quoted: the client would resolve a '..' of the URL itself
        refusal(client.get(f"/api/scenes/{quote(path, safe='')}"), status, "path")


def test_a_scene_linked_out_of_the_workspace_is_403(client, scene_ws, tmp_path):
    outside = tmp_path / "outside.toml"
    outside.write_text(SCENE)
    os.symlink(outside, scene_ws / "scenes" / "link.toml")
    refusal(client.get("/api/scenes/scenes/link.toml"), 403, "path")


def test_saving_out_of_the_workspace_is_403_and_writes_nothing(client, scene_ws, tmp_path):
    for to in ("../out.toml", "/tmp/out.toml", ".studio/out.toml"):
        r = client.post("/api/scenes/save", json={"path": "scenes/two.toml", "to": to})
        refusal(r, 403, "to")
    assert not (tmp_path / "out.toml").exists()
    assert not (scene_ws / ".studio" / "out.toml").exists()
    r = client.post("/api/scenes/save", json={"path": "scenes/two.toml", "to": "scenes/a.txt"})
    refusal(r, 422, "to")
    r = client.post("/api/scenes/save", json={"path": "scenes/two.toml", "to": "presets/s.toml"})
    refusal(r, 422, "to")
    r = client.post("/api/scenes/save", json={"path": "scenes/two.toml", "overwrite": "yes"})
    refusal(r, 422, "overwrite")


@pytest.mark.parametrize(
    ("key", "ref"),
    [("model", "../../elsewhere/m.obj"), ("preset", "../../elsewhere/p.toml")],
)
def test_a_scene_naming_a_file_outside_the_workspace_is_403(client, scene_ws, tmp_path, key, ref):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "m.obj").write_text(GROUND)
    (elsewhere / "p.toml").write_text(GROUND_PRESET)
    text = SCENE.replace(
        'model = "models/ground.obj"' if key == "model" else 'preset = "presets/ground.toml"',
        f'{key} = "{ref}"',
    )
    (scene_ws / "scenes" / "bad.toml").write_text(text)
    body = refusal(client.get("/api/scenes/scenes/bad.toml"), 403, f"objects[1].{key}")
    assert body["value"] == ref
    for route in ("/api/scenes/render", "/api/scenes/save"):
        r = client.post(route, json={"path": "scenes/bad.toml"})
        assert refusal(r, 403, f"objects[1].{key}")["value"] == ref
    assert (scene_ws / "scenes" / "bad.toml").read_text() == text


def test_a_workspace_preset_whose_texture_file_lies_outside_is_403(client, scene_ws, tmp_path):
    secret = tmp_path / "secret.png"
    Image.new("RGBA", (8, 8), (255, 0, 255, 255)).save(secret)
    preset = GROUND_PRESET.replace(
        '[texture]\ngenerator = "cel"\nshape = [16, 128]\n[texture.params]\nlevels = 2\n'
        "shadow = [0.3, 0.25, 0.2]\nlight = [0.85, 0.8, 0.65]\n",
        f'[texture]\nfile = "{secret}"\n',
    )
    assert "secret.png" in preset
    (scene_ws / "scenes" / "presets" / "ground.toml").write_text(preset)
    for r in (
        client.get("/api/scenes/scenes/two.toml"),
        client.post("/api/scenes/render", json={"path": "scenes/two.toml"}),
    ):
        body = refusal(r, 403, "objects[1].preset (texture.file)")
        assert body["value"] == str(secret)


def test_a_model_whose_buffer_lies_outside_is_403_when_rendered(client, scene_ws, tmp_path):
    """A glTF inside the workspace whose buffer is outside: the model's own files are
    confined too (``load_model(root=...)``), when the scene is loaded for a render."""
    (tmp_path / "tri.bin").write_bytes(np.zeros(36, dtype="<u1").tobytes())
    doc = {
        "asset": {"version": "2.0"},
        "buffers": [{"uri": "../../../tri.bin", "byteLength": 36}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [0, 0, 0]}
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }  # fmt: skip
    (scene_ws / "scenes" / "models" / "tri.gltf").write_text(json.dumps(doc))
    text = SCENE.replace('model = "models/ground.obj"', 'model = "models/tri.gltf"')
    (scene_ws / "scenes" / "gltf.toml").write_text(text)
    r = client.post("/api/scenes/render", json={"path": "scenes/gltf.toml"})
    refusal(r, 403, "objects[1].model")


@pytest.mark.parametrize(
    ("looks", "status", "param"),
    [
        ({"nobody": {"alpha": "front"}}, 404, "looks"),
        ({"ball": {"alpha": "sideways"}}, 422, "looks.ball.alpha"),
        ({"ball": {"samples": 3}}, 422, "looks.ball.samples"),
        ({"ball": {"samples": "many"}}, 422, "looks.ball.samples"),
        ({"ball": {"no_such_field": 1}}, 422, "looks.ball.no_such_field"),
        ({"ball": {"shape_amount": 0.5}}, 422, "looks.ball.shape_amount"),  # a Look rule
        ({"ball": {"pattern_scale": 2.0}}, 422, "looks.ball.pattern_scale"),  # another
        ({"ground": {"outline": {"width": -2}}}, 422, "looks.ground.outline.width"),
        ({"ground": {"params": {"nope": 1}}}, 422, "looks.ground.params.nope"),
        ({"ground": {"background": [2, 0, 0]}}, 422, "looks.ground.background"),
        ({"ball": [1, 2]}, 422, "looks.ball"),
        ([1, 2], 422, "looks"),
    ],
)
def test_bad_look_edits_are_4xx_naming_the_field(client, scene_ws, looks, status, param):
    for route in ("/api/scenes/render", "/api/scenes/save"):
        r = client.post(route, json={"path": "scenes/two.toml", "looks": looks})
        body = refusal(r, status, param)
        if status == 422 and isinstance(looks, dict) and isinstance(looks.get("ball"), dict):
            field = param.rsplit(".", 1)[-1]
            assert body["value"] == looks["ball"][field], body
    assert (scene_ws / "scenes" / "two.toml").read_text() == SCENE  # nothing saved


@pytest.mark.parametrize("number", ["NaN", "Infinity", "1e400"])
def test_non_finite_look_values_are_422_with_the_value_described(client, scene_ws, number):
    text = '{"path": "scenes/two.toml", "looks": {"ball": {"shape_amount": NUMBER}}}'
    text = text.replace("NUMBER", number)
    for route in ("/api/scenes/render", "/api/scenes/save"):
        body = refusal(client.post(route, content=text, headers=JSON), 422)
        assert body["param"] == "looks.ball.shape_amount", body
        assert "JSON number" in json.dumps(body["value"]), body


@pytest.mark.parametrize(
    ("content", "status"),
    [
        (b"\xff\xfe not text", 422),
        (b"[[objects]\nname = ", 422),
        (b"[" * 200 + b"]" * 200, 422),
        (b"# " + b"x" * (1024 * 1024 + 1), 413),
    ],
)
def test_unreadable_scene_files_are_4xx(client, scene_ws, content, status):
    (scene_ws / "scenes" / "broken.toml").write_bytes(content)
    refusal(client.get("/api/scenes/scenes/broken.toml"), status, "path")
    refusal(client.post("/api/scenes/render", json={"path": "scenes/broken.toml"}), status, "path")


def test_unknown_keys_and_bad_sizes_are_422(client, scene_ws):
    base = {"path": "scenes/two.toml"}
    refusal(client.post("/api/scenes/render", json={**base, "to": "x.toml"}), 422, "to")
    refusal(client.post("/api/scenes/save", json={**base, "size": [8, 8]}), 422, "size")
    refusal(client.post("/api/scenes/render", json={**base, "size": [0, 8]}), 422, "size")
    refusal(client.post("/api/scenes/render", json={**base, "size": [5000, 5000]}), 413, "size")


_hostile = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.sampled_from(["front", "depth", "lambert", "object", "../x", "\ud800"]),
)
_any = st.recursive(
    _hostile,
    lambda kids: (
        st.lists(kids, max_size=3) | st.dictionaries(st.text(max_size=6), kids, max_size=3)
    ),
    max_leaves=6,
)
_look = st.dictionaries(
    st.sampled_from(["x_source", "detail_source", "alpha", "samples", "params", "outline",
                     "shape", "background"]) | st.text(max_size=6),
    _any,
    max_size=3,
)  # fmt: skip
_body = st.fixed_dictionaries(
    {},
    optional={
        "path": st.sampled_from(["scenes/two.toml", "../x.toml", "scenes"]) | _any,
        "looks": st.dictionaries(st.sampled_from(["ball", "ground"]) | st.text(max_size=4),
                                 _look | _any, max_size=2) | _any,
        "size": st.just([16, 12]) | _any,
        "to": st.sampled_from(["scenes/fuzz.toml", "../fuzz.toml"]) | _any,
        "overwrite": _any,
    },
)  # fmt: skip


@settings(
    max_examples=120,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    route=st.sampled_from(["/api/scenes/render", "/api/scenes/export", "/api/scenes/save"]),
    body=_body,
)
def test_fuzzed_scene_requests_never_get_a_5xx(client, scene_ws, route, body):
    if not route.endswith("save") and body.get("size") is None:
        body["size"] = [16, 12]  # small renders keep each example cheap
    text = json.dumps(body, allow_nan=True).encode("utf-8", "surrogatepass")
    r = client.post(route, content=text, headers=JSON)
    assert r.status_code < 500, (r.status_code, r.text[:400])
    if r.status_code >= 400:
        refusal(r, r.status_code)
