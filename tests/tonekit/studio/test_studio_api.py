"""The studio's HTTP API: the documented answers, codes and paths (README, "Studio")."""

from __future__ import annotations

import io
import json
import re
import zipfile

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image
from tonekit.renderer.look import FIELD as LOOK_FIELD

from tonekit import generators
from tonekit.cli import cli
from tonekit.presets import LIGHT_KEYS

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def png_size(data: bytes) -> tuple[int, int]:
    img = Image.open(io.BytesIO(data))
    assert img.format == "PNG" and img.mode == "RGBA"
    return img.size


def error_of(r, status: int, param) -> dict:
    assert r.status_code == status, r.text
    body = r.json()
    assert body["param"] == param, body
    assert isinstance(body["error"], str) and body["error"]
    return body


# ---------------------------------------------------------------- generators
def test_generators_are_the_cli_json(client):
    res = CliRunner().invoke(cli, ["texture", "list", "--json"])
    assert res.exit_code == 0, res.output
    r = client.get("/api/generators")
    assert r.status_code == 200
    assert r.json() == json.loads(res.output)


@pytest.mark.parametrize("name", generators.names())
def test_every_generator_at_its_defaults_gives_a_png_of_the_size(client, name):
    r = client.post("/api/texture", json={"generator": name, "size": [40, 24], "seed": 3})
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "image/png"
    assert png_size(r.content) == (40, 24)


def test_same_seed_same_bytes_and_another_seed_other_bytes(client):
    body = {"generator": "stipple", "size": [64, 32], "seed": 5}
    a = client.post("/api/texture", json=body).content
    assert client.post("/api/texture", json=body).content == a
    assert client.post("/api/texture", json={**body, "seed": 6}).content != a


def test_tam_preview_is_its_levels_side_by_side(client):
    r = client.post(
        "/api/texture", json={"generator": "hatching", "size": [32, 32], "tam_levels": 4}
    )
    assert r.status_code == 200, r.text
    assert png_size(r.content) == (4 * 32, 32)
    img = np.asarray(Image.open(io.BytesIO(r.content)), dtype=float)[..., :3].mean(axis=(0, 2))
    assert img[:32].mean() < img[-32:].mean()  # darkest level on the left, as x picks it


@pytest.mark.parametrize(
    ("params", "param", "value"),
    [
        ({"levels": 1}, "levels", 1),  # below its range [2, 256]
        ({"levels": "four"}, "levels", "four"),  # wrong type
        ({"softness": float("1e400")}, "softness", None),  # JSON infinity is refused as a number
        ({"levles": 3}, "levles", 3),  # unknown name
        ({"shadow": [2, 0, 0]}, "shadow", [2, 0, 0]),  # colour out of [0, 1]
        ({"shadow": ["x", 0, 0]}, "shadow", ["x", 0, 0]),  # colour of the wrong type
    ],
)
def test_bad_parameters_are_422_naming_the_parameter(client, params, param, value):
    if param == "softness":
        r = client.post(
            "/api/texture",
            content=b'{"generator": "cel", "params": {"softness": "inf"}}',
            headers={"Content-Type": "application/json"},
        )
        body = error_of(r, 422, "softness")
        assert body["value"] == "inf"
        return
    r = client.post("/api/texture", json={"generator": "cel", "params": params})
    body = error_of(r, 422, param)
    assert body["value"] == value
    assert param in body["error"]


def test_unknown_param_suggests_the_closest(client):
    body = error_of(
        client.post("/api/texture", json={"generator": "cel", "params": {"levles": 3}}),
        422,
        "levles",
    )
    assert "did you mean 'levels'" in body["error"]


@pytest.mark.parametrize(
    ("body", "status", "param"),
    [
        ({"generator": "hatchin"}, 404, "generator"),
        ({"generator": 7}, 422, "generator"),
        ({"generator": "cel", "size": [0, 10]}, 422, "size"),
        ({"generator": "cel", "size": [10.5, 10]}, 422, "size"),
        ({"generator": "cel", "size": "256x128"}, 422, "size"),
        ({"generator": "cel", "size": [100000, 100000]}, 413, "size"),
        ({"generator": "cel", "seed": -1}, 422, "seed"),
        ({"generator": "cel", "seed": 2**80}, 422, "seed"),
        ({"generator": "cel", "tam_levels": 4}, 422, "tam_levels"),  # cel has no TAM
        ({"generator": "hatching", "tam_levels": 1}, 422, "tam_levels"),
        ({"generator": "cel", "colour": 1}, 422, "colour"),  # unknown key of the body
    ],
)
def test_bad_requests_get_the_documented_codes(client, body, status, param):
    error_of(client.post("/api/texture", json=body), status, param)


def test_unknown_generator_suggests_the_closest(client):
    body = error_of(client.post("/api/texture", json={"generator": "hatchin"}), 404, "generator")
    assert "did you mean 'hatching'" in body["error"] and body["value"] == "hatchin"


def test_over_the_memory_budget_is_413(workspace):
    from starlette.testclient import TestClient

    from tonekit.studio.app import create_app

    app = create_app(workspace, max_memory="1M")
    with TestClient(app, base_url="http://127.0.0.1") as small:
        r = small.post("/api/texture", json={"generator": "cel", "size": [1024, 1024]})
        body = error_of(r, 413, "size")
        assert "memory budget" in body["error"] and "--max-memory" in body["error"]
        assert (
            small.post("/api/texture", json={"generator": "cel", "size": [64, 32]}).status_code
            == 200
        )


def test_body_checks(client):
    headers = {"Content-Type": "application/json"}
    r = client.post("/api/texture", content=b"{not json", headers=headers)
    error_of(r, 422, "body")
    error_of(client.post("/api/texture", content=b"[1, 2]", headers=headers), 422, "body")
    r = client.post("/api/texture", content=b"x" * (300 * 1024), headers=headers)
    error_of(r, 413, "body")
    r = client.post(
        "/api/texture", content=b'{"generator": "cel"}', headers={"Content-Type": "text/plain"}
    )
    error_of(r, 415, "body")
    r = client.post(
        "/api/texture", json={"generator": "cel"}, headers={"Origin": "http://evil.example"}
    )
    error_of(r, 403, "origin")
    assert client.get("/api/generators", headers={"Host": "evil.example"}).status_code == 400


# --------------------------------------------------------------------- QA
def test_report_measures_and_warns_only_for_claimed_properties(client):
    ok = client.post("/api/texture/report", json={"generator": "cel", "size": [64, 32]}).json()
    assert {m["name"] for m in ok["metrics"]} >= {"tone_spearman", "seam_x", "alpha_min"}
    assert ok["warnings"] == []
    tone = next(v for v in ok["verdicts"] if v["claim"] == "tone rises along x")
    assert tone["ok"] and tone["claimed"]
    # the ramp reversed by hand: cel claims a rising tone, so this is a warning
    bad = client.post(
        "/api/texture/report",
        json={
            "generator": "cel",
            "size": [64, 32],
            "params": {"shadow": [1, 1, 1], "light": [0, 0, 0]},
        },
    ).json()
    assert len(bad["warnings"]) == 1 and bad["warnings"][0].startswith("tone rises along x: no")
    # inverse lighting falls by design: it does not claim a rising tone, so no warning
    inv = client.post("/api/texture/report", json={"generator": "inverse_lighting"}).json()
    tone = next(v for v in inv["verdicts"] if v["claim"] == "tone rises along x")
    assert not tone["ok"] and not tone["claimed"] and inv["warnings"] == []


def test_tiling_is_claimed_along_the_wrap_axes(client):
    r = client.post("/api/texture/report", json={"generator": "stipple", "size": [64, 32]}).json()
    claimed = {v["claim"] for v in r["verdicts"] if v["claimed"]}
    assert "pattern tiles along y" in claimed and "pattern tiles along x" not in claimed
    off = client.post(
        "/api/texture/report",
        json={"generator": "stipple", "size": [64, 32], "params": {"wrap": False}},
    ).json()
    assert not any(v["claimed"] for v in off["verdicts"] if "tiles" in v["claim"])


# ---------------------------------------------------------------- downloads
def test_png_download_is_the_cli_texture(client, tmp_path):
    r = client.post(
        "/api/texture/download",
        json={"generator": "hatching", "size": [64, 32], "seed": 2, "params": {"levels": 5}},
    )
    assert r.status_code == 200, r.text
    assert 'filename="hatching_64x32_seed2.png"' in r.headers["content-disposition"]
    out = tmp_path / "cli.png"
    res = CliRunner().invoke(
        cli,
        [
            "texture",
            "hatching",
            "--size",
            "64x32",
            "--seed",
            "2",
            "--set",
            "levels=5",
            "-o",
            str(out),
        ],
    )
    assert res.exit_code == 0, res.output
    assert r.content == out.read_bytes()


def test_tam_tiff_download_loads_as_a_tam(client, tmp_path):
    from tonekit.io import load_tam

    r = client.post(
        "/api/texture/download",
        json={"generator": "stipple", "size": [32, 32], "format": "tam_tiff", "tam_levels": 3},
    )
    assert r.status_code == 200, r.text
    path = tmp_path / "t.tif"
    path.write_bytes(r.content)
    assert load_tam(path).shape == (3, 32, 32, 4)
    error_of(
        client.post("/api/texture/download", json={"generator": "cel", "format": "tam_tiff"}),
        422,
        "tam_levels",
    )
    error_of(
        client.post("/api/texture/download", json={"generator": "cel", "format": "jpg"}),
        422,
        "format",
    )


# ----------------------------------------------------------------- the Look
def test_look_fields_are_the_look_table(client):
    from tonekit.renderer.look import LOOK_FIELDS, OUTLINE_FIELDS
    from tonekit.renderer.sources import DETAIL_SOURCE_TABLE

    data = client.get("/api/look/fields").json()
    assert [f["name"] for f in data["fields"]] == [f.name for f in LOOK_FIELDS]
    assert [f["name"] for f in data["outline"]] == [f.name for f in OUTLINE_FIELDS]
    assert set(data["sources"]["detail_source"]) == {s.name for s in DETAIL_SOURCE_TABLE}
    depth = data["sources"]["detail_source"]["depth"]["params"]
    assert {p["name"] for p in depth} >= {"z_min", "r"}
    alpha = next(f for f in data["fields"] if f["name"] == "alpha")
    assert alpha["choices"] == ["opaque", "naive", "front", "layered"] and alpha["doc"]
    for f in data["fields"]:  # the descriptor's own JSON form, and the option that sets it
        assert f == {**LOOK_FIELD[f["name"]].to_json(), "option": LOOK_FIELD[f["name"]].option}
    assert [
        k["name"] for k in next(f for f in data["fields"] if f["name"] == "outline")["keys"]
    ] == [f.name for f in OUTLINE_FIELDS]
    assert {k["name"] for k in data["lights"]} == set(LIGHT_KEYS)
    space = next(k for k in data["lights"] if k["name"] == "space")
    assert space["choices"] == list(LIGHT_KEYS["space"].choices)


def test_look_rules_are_the_looks_own(client):
    """The page hides a field by the rules the Look itself checks (GET /api/look/fields)."""
    from tonekit.renderer import Look, LookError
    from tonekit.renderer.look import FIELD_RULES

    rules = client.get("/api/look/fields").json()["rules"]
    assert rules == [r.to_json() for r in FIELD_RULES]
    assert {r["field"] for r in rules} == {"shape_amount", "shape_detail", "pattern_scale"}
    for rule in FIELD_RULES:  # each rule holds for its values and is refused without them
        set_value = {"shape_amount": 0.5, "shape_detail": True, "pattern_scale": 2.0}[rule.field]
        Look(**{rule.needs: rule.values[0], rule.field: set_value})
        other = next(c for c in LOOK_FIELD[rule.needs].choices if c not in rule.values)
        with pytest.raises(LookError, match=rule.field):
            Look(**{rule.needs: other, rule.field: set_value})


def test_the_page_restates_no_look_rule_and_no_limit():
    # The page builds its controls from the API's descriptors and rules; a field name of a
    # rule, or a limit the server holds (TAM levels 2-32, 2048 px texture sides), written
    # into the page again would be a second copy that drifts.
    from tonekit.renderer.look import FIELD_RULES

    from tonekit.studio.routes import STATIC

    page = (STATIC / "studio.js").read_text() + (STATIC / "index.html").read_text()
    for rule in FIELD_RULES:
        assert rule.field not in page, rule.field
    for limit in (generators.TAM_LEVELS.high, 2048):
        assert not re.search(rf"\b{limit}\b", page), limit


def test_tam_limits_are_the_generators(client):
    body = {"generator": "hatching", "size": [32, 32]}
    top = generators.TAM_LEVELS.high
    assert client.post("/api/texture", json={**body, "tam_levels": top}).status_code == 200
    r = client.post("/api/texture", json={**body, "tam_levels": top + 1})
    assert r.status_code == 422 and r.json()["param"] == "tam_levels"
    assert f"expected a value in [2, {top}], got {top + 1}" in r.json()["error"]
    tam = next(g for g in client.get("/api/generators").json() if g["name"] == "hatching")["tam"]
    assert [a["name"] for a in tam["args"]] == ["levels", "detail_rows", "detail"]
    assert tam["args"][0]["high"] == top


def test_models_lists_builtins_and_workspace_files(client, workspace):
    (workspace / "models").mkdir()
    (workspace / "models" / "cup.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (workspace / ".studio").mkdir()
    (workspace / ".studio" / "hidden.obj").write_text("")
    data = client.get("/api/models").json()
    assert "builtin:spot" in data["builtin"]
    assert data["workspace"] == ["models/cup.obj"]


@pytest.mark.gl
def test_look_render_gives_a_png_of_the_size(client):
    r = client.post("/api/look/render", json={"preset": "classic_toon", "size": [64, 48]})
    assert r.status_code == 200, r.text
    assert png_size(r.content) == (64, 48)
    cam = {"eye": [0.0, 0.3, 2.5], "target": [0.0, 0.0, 0.0], "up": [0, 1, 0], "fov": 35}
    other = client.post(
        "/api/look/render",
        json={"preset": "classic_toon", "model": "builtin:sphere", "size": [64, 48], "camera": cam},
    )
    assert other.status_code == 200, other.text
    assert other.content != r.content


@pytest.mark.parametrize(
    ("body", "status", "param"),
    [
        ({"preset": "hologramm"}, 404, "preset"),
        ({"model": "builtin:cow"}, 404, "model"),
        ({"look": {"alpha": "opaqe"}}, 422, "look.alpha"),
        ({"look": {"detial_source": "depth"}}, 422, "look.detial_source"),
        ({"texture": {"generator": "cel", "params": {"levels": 0}}}, 422, "texture.params.levels"),
        ({"texture": {"generator": "nope"}}, 404, "texture.generator"),
        ({"texture": {"frames": 4}}, 422, "texture.frames"),  # hologram... cel is not animated
        ({"camera": {"eye": [0, 0, "x"]}}, 422, "camera.eye"),
        ({"camera": {"fov": 500}}, 422, "camera.fov"),
        ({"size": [5000, 5000]}, 413, "size"),
        ({"lights": [{"kind": "spot"}]}, 422, "lights[0].kind"),
    ],
)
def test_look_render_refusals(client, body, status, param):
    error_of(client.post("/api/look/render", json=body), status, param)


def test_look_value_is_echoed(client):
    body = error_of(
        client.post("/api/look/render", json={"look": {"alpha": "opaqe"}}), 422, "look.alpha"
    )
    assert body["value"] == "opaqe" and "opaqe" in body["error"]


# ----------------------------------------------------------- paths (403)
@pytest.mark.parametrize(
    "model",
    ["../outside.obj", "/etc/passwd", "models/../../outside.obj", "a\\..\\b.obj", "link.obj"],
)
def test_paths_outside_the_workspace_are_403(client, workspace, model):
    outside = workspace.parent / "outside.obj"
    outside.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (workspace / "link.obj").symlink_to(outside)  # a symlink out
    error_of(client.post("/api/look/render", json={"model": model}), 403, "model")


def test_preset_names_that_are_paths_are_403(client, workspace):
    (workspace.parent / "secret.toml").write_text("x = 1\n")
    for name in ("..%2Fsecret", "..%2F..%2Fetc%2Fpasswd", "a%2Fb", "..%5Csecret", "x%2F..%2F.."):
        r = client.get(f"/api/presets/{name}")
        assert r.status_code == 403, (name, r.text)
        r = client.post(f"/api/presets/{name}", json={})
        assert r.status_code == 403, (name, r.text)
    assert (workspace.parent / "secret.toml").read_text() == "x = 1\n"


def test_a_symlinked_presets_folder_that_leaves_is_403(client, workspace, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (workspace / "presets").symlink_to(elsewhere)
    error_of(client.post("/api/presets/mine", json={}), 403, "name")
    assert not any(elsewhere.iterdir())


def test_served_files_are_only_the_pages(client):
    assert client.get("/three/package.json").status_code == 404
    assert client.get("/three/..%2F..%2F..%2Fetc%2Fpasswd").status_code == 404
    assert client.get("/exports/0123456789abcdef01234567/..%2F..%2Fpresets").status_code in (
        403,
        404,
    )
    assert client.get("/exports/not-a-key/index.html").status_code == 404
    assert client.get("/static/..%2Fapp.py").status_code == 404
    page = client.get("/")
    assert page.status_code == 200 and "tonekit studio" in page.text


# ---------------------------------------------------------------- presets
def test_presets_list_has_the_shipped_ones(client):
    from tonekit.presets import preset_names

    rows = client.get("/api/presets").json()
    assert {r["name"] for r in rows if r["source"] == "shipped"} == set(preset_names())


def test_read_a_shipped_preset(client):
    data = client.get("/api/presets/hologram").json()
    assert data["source"] == "shipped" and 'generator = "hologram"' in data["toml"]
    st = data["state"]
    assert st["texture"]["generator"] == "hologram" and st["texture"]["size"] == [256, 64]
    assert st["look"]["detail_source"] == "depth" and st["model"] == "builtin:bunny"
    error_of(client.get("/api/presets/hologramm"), 404, "name")


STATE = {
    "preset": "hologram",
    "model": "builtin:sphere",
    "texture": {"generator": "cel", "params": {"levels": 4}, "seed": 7, "size": [128, 32]},
    "look": {"x_source": "half_lambert", "detail_source": "depth", "alpha": "front"},
    "lights": [{"kind": "directional", "direction": [0.0, 1.0, 1.0], "space": "camera"}],
    "summary": "four cel bands on a sphere, fading with depth",
}


def test_save_then_load_round_trips(client, workspace):
    r = client.post("/api/presets/four_bands", json=STATE)
    assert r.status_code == 201, r.text
    assert r.json()["path"] == "presets/four_bands.toml"
    assert (workspace / "presets" / "four_bands.toml").is_file()
    rows = client.get("/api/presets").json()
    assert {"name": "four_bands", "source": "workspace"}.items() <= next(
        r for r in rows if r["name"] == "four_bands"
    ).items()
    st = client.get("/api/presets/four_bands").json()["state"]
    assert st["source"] == "workspace" and st["summary"] == STATE["summary"]
    assert st["model"] == "builtin:sphere"
    assert st["texture"]["generator"] == "cel" and st["texture"]["params"]["levels"] == 4
    assert st["texture"]["seed"] == 7 and st["texture"]["size"] == [128, 32]
    assert st["look"]["x_source"] == "half_lambert" and st["look"]["alpha"] == "front"
    assert st["lights"][0]["direction"] == [0.0, 1.0, 1.0]
    # the loaded state saved again gives the same file
    again = {k: st[k] for k in ("model", "texture", "look", "lights", "summary")}
    again |= {"preset": "workspace:four_bands", "overwrite": True}
    text = (workspace / "presets" / "four_bands.toml").read_text()
    assert client.post("/api/presets/four_bands", json=again).status_code == 201
    body = (workspace / "presets" / "four_bands.toml").read_text()
    assert body.split("\n", 2)[2] == text.split("\n", 2)[2]  # the header names the base


def test_save_refuses_to_replace_without_overwrite(client):
    assert client.post("/api/presets/p1", json=STATE).status_code == 201
    error_of(client.post("/api/presets/p1", json=STATE), 409, "name")
    assert client.post("/api/presets/p1", json={**STATE, "overwrite": True}).status_code == 201


def test_save_validates_with_the_preset_schema(client, workspace):
    bad = {**STATE, "look": {"alpha": "see-through"}}
    error_of(client.post("/api/presets/p2", json=bad), 422, "look.alpha")
    error_of(client.post("/api/presets/bad%20name", json=STATE), 422, "name")
    assert not (workspace / "presets" / "p2.toml").exists()


def test_saved_workspace_model_is_relative_to_the_preset(client, workspace):
    (workspace / "models").mkdir()
    (workspace / "models" / "tri.obj").write_text(
        "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n"
    )
    r = client.post("/api/presets/tri", json={"model": "models/tri.obj"})
    assert r.status_code == 201, r.text
    assert 'model = "../models/tri.obj"' in r.json()["toml"]
    assert client.get("/api/presets/tri").json()["state"]["model"] == "models/tri.obj"


@pytest.mark.gl
def test_a_saved_preset_renders_with_tonekit_render(client, workspace, tmp_path):
    assert client.post("/api/presets/four_bands", json=STATE).status_code == 201
    path = workspace / "presets" / "four_bands.toml"
    out = tmp_path / "four_bands.png"
    res = CliRunner().invoke(
        cli, ["render", "--preset", str(path), "--size", "48x48", "-o", str(out)]
    )
    assert res.exit_code == 0, res.output
    assert png_size(out.read_bytes()) == (48, 48)
    # and the studio's render of the same preset is the same picture
    r = client.post("/api/look/render", json={"preset": "workspace:four_bands", "size": [48, 48]})
    assert r.status_code == 200, r.text
    mine = np.asarray(Image.open(io.BytesIO(r.content)), dtype=float)
    theirs = np.asarray(Image.open(out).convert("RGBA"), dtype=float)
    assert np.abs(mine - theirs).mean() < 1.0


# ---------------------------------------------------------------- exports
@pytest.fixture(scope="module")
def three():
    """three.js in tonekit's cache (installed with npm on first use, as the studio does)."""
    from tonekit.three_cache import ThreeError, three_dir

    try:
        return three_dir()
    except ThreeError as exc:  # no npm on this machine
        pytest.skip(f"three.js cannot be installed: {exc}")


def test_view_export_is_served_from_the_workspace(client, workspace, three):
    r = client.post("/api/look/export", json={"preset": "classic_toon", "size": [64, 64]})
    assert r.status_code == 200, r.text
    data = r.json()
    assert data["url"] == f"/exports/{data['key']}/index.html?interactive=1"
    assert (workspace / ".studio" / "exports" / data["key"] / "index.html").is_file()
    page = client.get(data["url"])
    assert page.status_code == 200 and '"three": "/three/build/three.module.js"' in page.text
    scene = client.get(f"/exports/{data['key']}/scene.json").json()
    assert scene["size"] == [64, 64]
    three = client.get("/three/build/three.module.js")
    assert three.status_code == 200 and "javascript" in three.headers["content-type"]
    # the same state is the same folder
    assert (
        client.post("/api/look/export", json={"preset": "classic_toon", "size": [64, 64]}).json()
        == data
    )


def test_export_download_is_a_zip_of_the_export(client):
    r = client.post(
        "/api/export", json={"preset": "classic_toon", "target": "glsl", "size": [32, 32]}
    )
    assert r.status_code == 200, r.text
    names = zipfile.ZipFile(io.BytesIO(r.content)).namelist()
    assert "tonekit_glsl/look.json" in names and any(n.endswith("look.frag") for n in names)
    error_of(client.post("/api/export", json={"target": "unity"}), 422, "target")
    # what a target cannot express is refused by name
    r = client.post("/api/export", json={"look": {"alpha": "naive"}, "target": "blender"})
    error_of(r, 422, "look.alpha")
