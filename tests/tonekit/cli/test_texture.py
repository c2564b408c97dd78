"""`tonekit texture`: list, one texture, animated output, the sheet, and user errors."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from tonekit import generators, io
from tonekit.cli import cli


@pytest.fixture
def run():
    runner = CliRunner()

    def invoke(*args):
        return runner.invoke(cli, [str(a) for a in args], catch_exceptions=False)

    return invoke


def test_list_table_and_json(run):
    res = run("texture", "list")
    assert res.exit_code == 0
    for name in generators.names():
        assert name in res.output
    data = json.loads(run("texture", "list", "--json").output)
    assert {d["name"] for d in data} == set(generators.names())
    assert all("params" in d and isinstance(d["params"], list) for d in data)


def test_write_one_texture_matches_python_api(run, tmp_path):
    name = "cel"
    out = tmp_path / "cel.png"
    res = run("texture", name, "--size", "64x32", "--seed", 3, "--set", "levels=3", "-o", out)
    assert res.exit_code == 0, res.output
    tex = io.read_image(out)
    expected = generators.generate(name, (32, 64), rng=3, levels=3)
    assert tex.shape == (32, 64, 4)
    np.testing.assert_allclose(tex, expected, atol=0.5 / 255 + 1e-6)


def test_same_seed_same_bytes(run, tmp_path):
    for name in ("a.png", "b.png"):
        run("texture", generators.names()[0], "--size", "32x16", "--seed", 5, "-o", tmp_path / name)
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_animated_output(run, tmp_path):
    animated = [g.name for g in generators.all_generators() if g.animated]
    if not animated:
        pytest.skip("no animated generator registered")
    out = tmp_path / "anim.gif"
    res = run("texture", animated[0], "--size", "32x16", "--frames", 4, "-o", out)
    assert res.exit_code == 0, res.output
    assert io.read_frames(out).shape[:3] == (4, 16, 32)


def test_sheet(run, tmp_path):
    out = tmp_path / "sheet.png"
    res = run("texture", "sheet", "--size", "64x32", "-o", out)
    assert res.exit_code == 0, res.output
    img = io.read_image(out)
    assert img.shape[0] > 32 * (len(generators.names()) // 4) and img.shape[2] == 3


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["texture", "cell", "-o", "x.png"], "did you mean 'cel'"),
        (["texture", "cel", "--set", "levls=3", "-o", "x.png"], "did you mean 'levels'"),
        (["texture", "cel", "--set", "levels", "-o", "x.png"], "expected KEY=VALUE"),
        (["texture", "cel", "--set", "levels=many", "-o", "x.png"], "levels: expected an integer"),
        (["texture", "cel", "--size", "64by32", "-o", "x.png"], "'--size': expected WIDTHxHEIGHT"),
        (["texture", "cel", "-o", "x.bmp2"], "-o/--output: cannot write 'x.bmp2'"),
        (["texture", "noise", "--frames", "2", "-o", "x.png"], "-o/--output: cannot write"),
        (["texture", "cel", "--frames", "3", "-o", "x.gif"], "--frames: generator 'cel' is not"),
        (["texture", "cel", "-o", "no/such/dir/x.png"], "-o/--output: folder 'no/such/dir/'"),
        (["texture", "cel", "--bit-depth", "16", "-o", "x.webp"], "--bit-depth: .webp"),
        (["texture", "cel"], "Missing option '-o' / '--output'"),
        (["texture", "sheet", "-o", "x.bmp2"], "-o/--output: cannot write 'x.bmp2'"),
        (["texture", "noise", "--frames", "100000", "-o", "x.gif"], "--max-memory"),
        (["texture", "cel", "--max-memory", "lots", "-o", "x.png"], "--max-memory': expected"),
        (["texture", "cel", "--size", "512x512", "--max-memory", "1M", "-o", "x.png"], "4.0 MiB"),
        (["texture", "sheet", "--max-memory", "1M", "-o", "x.png"], "contact sheet of"),
    ],
)
def test_user_errors_are_one_line_naming_the_option(tmp_path, monkeypatch, args, needle):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(cli, args)
    assert res.exit_code in (1, 2), res.output  # 2: usage errors, 1: the others
    assert res.output.startswith("Error: ") and res.output.count("\n") == 1, res.output
    assert needle in res.output
    assert "Traceback" not in res.output and "Usage:" not in res.output
    assert not re.search(r"(?<![-\w])(path|frames|shape|bit_depth):", res.output)  # internal
    assert list(tmp_path.iterdir()) == []  # nothing written, not even a temp


def test_unknown_extension_lists_every_format_io_writes(tmp_path):
    res = CliRunner().invoke(cli, ["texture", "cel", "-o", str(tmp_path / "x.bmp2")])
    for ext in io.WRITE_FORMATS:
        assert ext in res.output
    assert ".jpg" in res.output
    res = CliRunner().invoke(
        cli, ["texture", "noise", "--frames", "2", "-o", str(tmp_path / "x.png")]
    )
    assert ".mp4" in res.output and ".gif" in res.output and ".png" not in res.output.split(";")[1]


def test_budget_refuses_before_work_and_can_be_raised(tmp_path, monkeypatch):
    out = tmp_path / "x.png"
    args = ["texture", "cel", "--size", "512x512", "-o", str(out)]  # 4 MiB of float32 RGBA
    monkeypatch.setenv("TONEKIT_MAX_MEMORY", "1M")
    res = CliRunner().invoke(cli, args)
    assert res.exit_code == 1 and "TONEKIT_MAX_MEMORY" in res.output and not out.exists()
    res = CliRunner().invoke(cli, [*args, "--max-memory", "5M"])
    assert res.exit_code == 0, res.output
    assert io.read_image(out).shape == (512, 512, 4)


def test_detail_at_bottom_flips_the_rows(tmp_path):
    top, bottom = tmp_path / "top.png", tmp_path / "bottom.png"
    base = ["texture", "xtoon_lod", "--size", "32x16", "--seed", "2"]
    assert CliRunner().invoke(cli, [*base, "-o", str(top)]).exit_code == 0
    res = CliRunner().invoke(cli, [*base, "--detail-at", "bottom", "-o", str(bottom)])
    assert res.exit_code == 0, res.output
    a, b = io.read_image(top), io.read_image(bottom)
    assert not np.array_equal(a, a[::-1])  # the test means something: rows differ
    np.testing.assert_array_equal(b, a[::-1])
    # what jot-lib style readers do: loading with detail_at="bottom" gives tonekit's layout back
    np.testing.assert_array_equal(io.load_tone_texture(bottom, detail_at="bottom"), a)


def test_detail_at_bottom_flips_every_frame(tmp_path):
    top, bottom = tmp_path / "top.tif", tmp_path / "bottom.tif"
    base = ["texture", "dissolve", "--size", "16x12", "--frames", "3"]
    assert CliRunner().invoke(cli, [*base, "-o", str(top)]).exit_code == 0
    assert (
        CliRunner().invoke(cli, [*base, "--detail-at", "bottom", "-o", str(bottom)]).exit_code == 0
    )
    np.testing.assert_array_equal(io.read_frames(bottom), io.read_frames(top)[:, ::-1])


def test_jpeg_output(tmp_path):
    if ".jpg" not in io.WRITE_FORMATS:
        pytest.skip("tonekit.io does not write JPEG yet")
    out = tmp_path / "cel.jpg"
    res = CliRunner().invoke(cli, ["texture", "cel", "--size", "64x32", "-o", str(out)])
    assert res.exit_code == 0, res.output
    img = io.read_image(out)
    assert img.shape[:2] == (32, 64)
    expected = generators.generate("cel", (32, 64), rng=0)[..., :3]
    assert np.abs(img[..., :3] - expected).mean() < 0.03  # lossy, but the same picture


def test_help_on_every_generator(run):
    for name in generators.names():
        res = run("texture", name, "--help")
        assert res.exit_code == 0
        for p in generators.get(name).params:
            assert p.name in res.output
    assert "--detail-at" in res.output and "--quiet" in res.output and "--max-memory" in res.output


# ---------------------------------------------------------------- progress bars


def _tonekit(*args, tty: bool, env=None, timeout=120):
    """Run the real ``tonekit`` script; stderr is a pseudo-terminal when ``tty``."""
    exe = Path(sys.executable).with_name("tonekit")
    full_env = {k: v for k, v in os.environ.items() if k != "TONEKIT_QUIET"} | (env or {})
    if not tty:
        res = subprocess.run(
            [str(exe), *map(str, args)], capture_output=True, env=full_env, timeout=timeout
        )
        return res.returncode, res.stderr.decode()
    import fcntl
    import pty
    import struct
    import termios

    master, slave = pty.openpty()
    # a terminal of 0 columns (a fresh pty) would make tqdm draw nothing
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    proc = subprocess.Popen(
        [str(exe), *map(str, args)], stdout=subprocess.PIPE, stderr=slave, env=full_env
    )
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 65536)
        except OSError:  # EIO: the child closed its end
            break
        if not data:
            break
        chunks.append(data)
    proc.communicate(timeout=timeout)
    os.close(master)
    return proc.returncode, b"".join(chunks).decode(errors="replace")


@pytest.mark.parametrize(
    ("args", "bar"),
    [
        (["noise", "--size", "32x16", "--frames", "6", "-o", "n.gif"], "6/6"),
        (["stipple", "--size", "64x32", "--set", "relax_iterations=4", "-o", "s.png"], "4/4"),
        (["sheet", "--size", "32x16", "-o", "sheet.png"], "sheet:"),
    ],
)
def test_progress_bar_on_a_terminal_only(tmp_path, args, bar):
    *opts, out = [str(tmp_path / a) if a.endswith((".gif", ".png")) else a for a in args]
    rc, err = _tonekit("texture", *opts, out, tty=True)
    assert rc == 0, err
    assert bar in err and "%|" in err, err  # a bar that counts the work, to its total
    drawn = Path(out).read_bytes()
    rc, err = _tonekit("texture", *opts, out, tty=False)
    assert rc == 0 and err == ""  # stderr a pipe: nothing at all
    assert Path(out).read_bytes() == drawn  # the bar does not change the result


def test_quiet_silences_the_bar_on_a_terminal(tmp_path):
    out = str(tmp_path / "s.png")
    opts = ["stipple", "--size", "32x16", "--set", "relax_iterations=2", "-o", out]
    for args, env in [
        (["texture", *opts, "-q"], None),  # the command's own -q
        (["-q", "texture", *opts], None),  # the group's -q
        (["texture", *opts], {"TONEKIT_QUIET": "1"}),
    ]:
        rc, err = _tonekit(*args, tty=True, env=env)
        assert rc == 0 and err.strip() == "", (args, err)


# ---------------------------------------------------------------- signals


@pytest.mark.parametrize(("signame", "status"), [("SIGINT", 130), ("SIGTERM", 143)])
def test_signal_stops_with_one_line_and_no_files(tmp_path, signame, status):
    exe = Path(sys.executable).with_name("tonekit")
    out = tmp_path / "long.tif"
    proc = subprocess.Popen(
        [str(exe), "texture", "noise", "--size", "256x128", "--frames", "1000", "-o", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env={k: v for k, v in os.environ.items() if k != "TONEKIT_MAX_MEMORY"},
    )
    time.sleep(4)  # past the imports, inside the generator
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(getattr(signal, signame))
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == status, stderr
    if signame == "SIGINT":
        assert stderr.decode().strip() == "Error: interrupted"
    assert list(tmp_path.iterdir()) == []


def test_warnings_are_one_line(capsys):
    import warnings

    import click

    from tonekit.cli import _Main

    @click.group(cls=_Main)
    def group():
        pass

    @group.command()
    def warn():
        warnings.warn("something odd\nover two lines", UserWarning, stacklevel=1)

    with pytest.raises(SystemExit) as exit_:
        group.main(["warn"], prog_name="tonekit")
    assert exit_.value.code == 0
    assert capsys.readouterr().err == "warning: something odd over two lines\n"


# --- TAMs: `--tam L`, `--detail-rows V`, `list`, and the sheet's TAM rows -----------------


def test_tam_writes_the_generators_tam(run, tmp_path):
    out = tmp_path / "tam.tif"
    res = run("texture", "hatching", "--tam", 6, "--size", "64x48", "--seed", 2, "-o", out)
    assert res.exit_code == 0, res.output
    assert "hatching TAM, 6 levels of 64x48" in res.output
    expected = generators.make_tam("hatching", (48, 64), levels=6, rng=2)
    np.testing.assert_allclose(io.load_tam(out), expected, atol=0.5 / 65535 + 1e-6)  # 16-bit


def test_tam_set_takes_the_tams_own_parameters(run, tmp_path):
    out = tmp_path / "stipple.exr"
    args = ("--tam", 4, "--size", "32x32", "--set", "dot_radius=2", "--bit-depth", "float")
    res = run("texture", "stipple", *args, "-o", out)
    assert res.exit_code == 0, res.output
    expected = generators.make_tam("stipple", (32, 32), levels=4, rng=0, dot_radius=2.0)
    default = generators.make_tam("stipple", (32, 32), levels=4, rng=0)
    back = io.load_tam(out)
    np.testing.assert_allclose(back, expected, atol=1e-6)
    assert np.abs(back - default).max() > 0.5  # the --set made a difference


def test_tam_detail_rows_writes_the_art_maps(run, tmp_path):
    out = tmp_path / "maps.exr"
    args = ("--tam", 3, "--detail-rows", 2, "--size", "64x32", "--bit-depth", "float")
    res = run("texture", "hatching", *args, "-o", out)
    assert res.exit_code == 0, res.output
    expected = generators.make_art_maps("hatching", (32, 64), levels=3, detail_rows=2, rng=0)
    back = io.load_art_maps(out)
    assert [b.shape for b in back] == [m.shape for m in expected]
    for b, m in zip(back, expected, strict=True):
        np.testing.assert_allclose(b, m, atol=1e-6)


def test_tam_detail_at_bottom_round_trips(run, tmp_path):
    out = tmp_path / "tam.tif"
    res = run(
        "texture", "hatching", "--tam", 3, "--size", "32x16", "--detail-at", "bottom", "-o", out
    )
    assert res.exit_code == 0, res.output
    expected = generators.make_tam("hatching", (16, 32), levels=3, rng=0)
    np.testing.assert_allclose(
        io.load_tam(out, detail_at="bottom"), expected, atol=0.5 / 65535 + 1e-6
    )


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["hatching", "--tam", "6", "-o", "tam.png"], "-o/--output: a TAM (--tam) is written as"),
        (
            ["cel", "--tam", "6", "-o", "tam.tif"],
            "--tam: generator 'cel' makes no TAM; generators with a TAM: hatching, stipple",
        ),
        (
            ["hatching", "--tam", "1", "-o", "tam.tif"],
            "--tam: expected a value in [2, 32], got 1",
        ),
        (["hatching", "--tam", "100", "-o", "tam.tif"], "--tam: expected a value in [2, 32]"),
        (["hatching", "--tam", "x", "-o", "tam.tif"], "'--tam'"),
        (["hatching", "--tam", "3", "--set", "levels=3", "-o", "t.tif"], "set with --tam L"),
        (["hatching", "--tam", "3", "--set", "widht=2", "-o", "t.tif"], "did you mean 'width'"),
        (["hatching", "--tam", "3", "--frames", "2", "-o", "t.tif"], "--frames: a TAM is not"),
        (["hatching", "--detail-rows", "2", "-o", "t.tif"], "--detail-rows: applies to a TAM"),
        (
            ["hatching", "--tam", "3", "--detail-rows", "0", "-o", "t.tif"],
            "--detail-rows: expected",
        ),
        (["hatching", "--tam", "3", "--size", "4x4", "-o", "t.tif"], "--size: "),
        (["hatching", "--tam", "3", "--bit-depth", "8", "-o", "t.exr"], "--bit-depth: .exr files"),
        (["hatching", "--tam", "6", "--max-memory", "1M", "-o", "t.tif"], "TAM hatching 6 levels"),
    ],
)
def test_tam_user_errors_are_one_line_naming_the_option(tmp_path, monkeypatch, args, needle):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(cli, ["texture", *args])
    assert res.exit_code in (1, 2), res.output
    assert res.output.startswith("Error: ") and res.output.count("\n") == 1, res.output
    assert needle in res.output
    assert "Traceback" not in res.output and "Usage:" not in res.output
    assert not re.search(r"(?<![-\w])(path|levels|detail_rows|shape|bit_depth):", res.output)
    assert list(tmp_path.iterdir()) == []


def test_list_shows_which_generators_make_tams(run):
    data = {d["name"]: d for d in json.loads(run("texture", "list", "--json").output)}
    with_tam = {n for n, d in data.items() if d["tam"] is not None}
    assert with_tam == set(generators.tam_names()) >= {"hatching", "stipple"}
    assert {p["name"] for p in data["hatching"]["tam"]["params"]} >= {"width", "cross_angle"}
    table = run("texture", "list").output
    assert "hatching [TAM]" in table and "cel [TAM]" not in table
    assert "hatching, stipple" in table


def test_sheet_has_a_row_of_tam_levels_per_tam_generator(run, tmp_path):
    from tonekit.sheet import SHEET_TAM_LEVELS, contact_sheet, generator_sheet, tam_strip

    h, w = 32, 64
    sheet = generator_sheet(shape=(h, w), seed=0)
    grid = contact_sheet(
        [(g.name, g((h, w), rng=0)) for g in generators.all_generators()],
        tile_size=(w, h),
        title="t",
    )
    names = generators.tam_names()
    strips = [
        tam_strip(
            f"{n} TAM", generators.make_tam(n, (h, h), levels=SHEET_TAM_LEVELS, rng=0), thumb=h
        )
        for n in names
    ]
    # The grid is unchanged on top; one strip per TAM generator below it, in tam_names order.
    assert sheet.shape[0] == grid.shape[0] + sum(s.shape[0] for s in strips)
    y = grid.shape[0]
    for strip in strips:
        np.testing.assert_array_equal(sheet[y : y + strip.shape[0], : strip.shape[1]], strip)
        y += strip.shape[0]
    # Through the CLI: the same picture.
    out = tmp_path / "sheet.png"
    res = run("texture", "sheet", "--size", f"{w}x{h}", "-o", out)
    assert res.exit_code == 0, res.output
    assert f"{len(names)} TAM rows" in res.output
    np.testing.assert_allclose(io.read_image(out), sheet, atol=0.5 / 255 + 1e-6)


def test_tam_strip_darkens_along_the_row_and_is_labelled():
    from tonekit.sheet import tam_strip

    thumb, n = 40, 6
    tam = generators.make_tam("hatching", (thumb, thumb), levels=n, rng=0)
    strip = tam_strip("hatching TAM", tam, thumb=thumb)
    pad, caption = 10, 22  # the sheet's layout constants
    assert strip.shape == (caption + thumb + caption + pad, n * (thumb + pad) + pad, 3)
    dark = []
    for k in range(n):
        x0 = pad + k * (thumb + pad)
        cell = strip[caption : caption + thumb, x0 : x0 + thumb]
        dark.append(1.0 - float(cell.mean()))
        label = strip[caption + thumb + 2 : caption + thumb + 20, x0 : x0 + thumb]
        assert label.min() < 0.5, f"no caption under level {k}"  # 'L{k}' is drawn
    assert dark[0] < 0.02 and (np.diff(dark) > 0.02).all()
    assert strip[:caption, pad : pad + 200].min() < 0.5  # the heading is drawn
