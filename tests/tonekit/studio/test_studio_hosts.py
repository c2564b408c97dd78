"""The ``Host`` names the studio answers: a DNS-rebinding page gets nothing, whatever the bind.

A page at ``http://evil.example:9000/`` whose name the attacker re-points at the studio's
address sends ``Host: evil.example:9000`` and ``Origin: http://evil.example:9000``: the two
agree, so only the ``Host`` check can refuse it.
"""

from __future__ import annotations

import warnings

import pytest
from click.testing import CliRunner

from tonekit.cli import cli

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient

BODY = {"generator": "cel", "size": [8, 4]}


def client_for(workspace, **options):
    from tonekit.studio.app import create_app

    return TestClient(create_app(workspace, texture_workers=1, **options), base_url="http://x")


def post(c, host, origin=None):
    headers = {"Host": host, **({"Origin": origin} if origin else {})}
    return c.post("/api/texture", json=BODY, headers=headers)


@pytest.mark.parametrize("bind", ["0.0.0.0", "::"])
def test_a_rebinding_page_is_refused_on_every_interface(workspace, bind):
    with client_for(workspace, host=bind) as c:
        r = post(c, "evil.example:9000", "http://evil.example:9000")
        assert r.status_code == 400, r.text
        body = r.json()
        assert body["param"] == "host" and body["value"] == "evil.example:9000"
        assert "--allowed-host" in body["error"]
        assert c.get("/api/generators", headers={"Host": "evil.example:9000"}).status_code == 400
        # loopback names are always answered
        for host in ("127.0.0.1:9000", "localhost:9000", "[::1]:9000", "LOCALHOST"):
            assert post(c, host, f"http://{host}").status_code == 200, host


def test_the_names_the_operator_lists_are_answered(workspace):
    with client_for(workspace, host="0.0.0.0", allowed_hosts=["studio.lan", "10.0.0.7"]) as c:
        for host in ("studio.lan:9000", "Studio.LAN.", "studio.lan", "10.0.0.7:9000"):
            assert post(c, host, f"http://{host}").status_code == 200, host
        assert post(c, "other.lan:9000").status_code == 400
        assert post(c, "studio.lan.evil.example").status_code == 400
        # an allowed Host with a foreign Origin is still a cross-site post
        r = post(c, "studio.lan:9000", "http://evil.example:9000")
        assert r.status_code == 403 and r.json()["param"] == "origin"


def test_a_specific_address_answers_that_address(workspace):
    with client_for(workspace, host="192.168.1.5") as c:
        assert post(c, "192.168.1.5:9000").status_code == 200
        assert post(c, "evil.example:9000", "http://evil.example:9000").status_code == 400


@pytest.mark.parametrize("name", ["http://studio.lan", "a b", "studio.lan:9000", "", "*"])
def test_bad_allowed_host_names_are_refused(workspace, name):
    from tonekit.studio.hosts import StudioConfigError

    with pytest.raises(StudioConfigError, match="--allowed-host"):
        client_for(workspace, host="0.0.0.0", allowed_hosts=[name])


def test_the_command_passes_its_allowed_hosts(workspace, monkeypatch):
    import uvicorn

    import tonekit.studio.app as studio_app
    import tonekit.three_cache as three_cache

    made = {}
    real = studio_app.create_app

    def spy(ws, **options):
        made.update(options)
        return real(ws, **options)

    monkeypatch.setattr(studio_app, "create_app", spy)
    monkeypatch.setattr(three_cache, "three_dir", lambda **k: workspace)
    monkeypatch.setattr(uvicorn.Server, "run", lambda self, *a, **k: None)
    args = ["studio", "--workspace", str(workspace), "--host", "0.0.0.0"]
    names = ["--allowed-host", "studio.lan", "--allowed-host", "b.lan"]
    res = CliRunner().invoke(cli, [*args, *names])
    assert res.exit_code == 0, res.output
    assert made["host"] == "0.0.0.0" and list(made["allowed_hosts"]) == ["studio.lan", "b.lan"]
    res = CliRunner().invoke(cli, [*args, "--allowed-host", "http://x"])
    assert res.exit_code == 2 and "--allowed-host" in res.output, res.output


def test_help_says_which_hosts_are_answered():
    res = CliRunner().invoke(cli, ["studio", "--help"])
    assert res.exit_code == 0
    text = " ".join(res.output.split())
    assert "--allowed-host" in text and "loopback" in text and "DNS rebinding" in text
