"""Outputs of one run: checked up front, committed together or not at all."""

import os
import sys
from pathlib import Path

import numpy as np
import pytest

from tonekit import io
from tonekit.errors import ImageIOError, OutputError, TonekitError
from tonekit.outputs import Outputs

IMG = np.full((4, 5, 3), 0.25, np.float32)


def listing(folder):
    return sorted(p.name for p in folder.iterdir())


def test_output_error_is_a_user_error():
    assert issubclass(OutputError, TonekitError)


def test_missing_folder_is_caught_before_any_work(tmp_path):
    with pytest.raises(OutputError, match=r"^-o/--output: folder '.*/nope/' does not exist$"):
        Outputs().add(tmp_path / "nope" / "a.png", option="-o/--output")


def test_parent_that_is_a_file(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(
        OutputError, match=r"^--aov: folder '.*f/sub/' cannot exist: '.*f' is a file"
    ):
        Outputs().add(tmp_path / "f" / "sub" / "a.exr", option="--aov")
    with pytest.raises(OutputError, match=r"^--aov: '.*f/' is a file, not a folder$"):
        Outputs().add(tmp_path / "f" / "a.exr", option="--aov")


@pytest.mark.skipif(
    sys.platform == "win32" or os.geteuid() == 0, reason="root writes into read-only folders"
)
def test_read_only_folder(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        with pytest.raises(OutputError, match=r"^-o/--output: folder '.*ro/' is not writable$"):
            Outputs().add(folder / "a.png", option="-o/--output")
    finally:
        folder.chmod(0o700)


def test_unwritable_folder_as_the_os_reports_it(tmp_path, monkeypatch):
    # What a non-root user gets from a read-only folder (root passes every access check).
    folder = tmp_path / "locked"
    folder.mkdir()
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: real(p, mode) and Path(p) != folder)
    with pytest.raises(OutputError, match=r"^--aov: folder '.*locked/' is not writable$"):
        Outputs().add(folder / "a.exr", option="--aov")


def test_path_that_is_a_folder(tmp_path):
    (tmp_path / "d.png").mkdir()
    with pytest.raises(OutputError, match="is a folder, expected a file path"):
        Outputs().add(tmp_path / "d.png", option="-o/--output")


def test_extension_is_checked_for_the_option(tmp_path):
    outs = Outputs()
    with pytest.raises(OutputError, match=r"^-o/--output: cannot write .*'\.bmp'; expected one of"):
        outs.add(tmp_path / "a.bmp", option="-o/--output")
    with pytest.raises(OutputError, match=r"^--aov: .*unsupported extension '\.png'; .*\.exr$"):
        outs.add(tmp_path / "a.png", option="--aov", formats=(".exr",))
    assert outs.add(tmp_path / "p.svg", option="--plot", formats=(".png", ".svg")).name == "p.svg"
    assert outs.add(tmp_path / "c.JPG", option="-o/--output").name == "c.JPG"


def test_same_output_twice_is_refused_whatever_the_spelling(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    outs = Outputs()
    outs.add("x.exr", option="-o/--output")
    with pytest.raises(OutputError, match=r"^--aov: 'sub/../x.exr' is also the -o/--output file"):
        outs.add("sub/../x.exr", option="--aov")
    os.symlink(tmp_path / "x.exr", tmp_path / "link.exr")
    with pytest.raises(OutputError, match="is also the -o/--output file"):
        outs.add(tmp_path / "link.exr", option="--aov")


def test_output_equal_to_an_input_is_refused(tmp_path):
    tone = tmp_path / "tone.png"
    io.write_image(tone, IMG)
    os.link(tone, tmp_path / "hard.png")
    tone_bytes = tone.read_bytes()
    outs = Outputs(inputs={"--texture": tone, "MODEL": "builtin:sphere", "--preset": None})
    with pytest.raises(OutputError, match=r"^-o/--output: '.*tone.png' is also the --texture"):
        outs.add(tone, option="-o/--output")
    with pytest.raises(OutputError, match="is also the --texture input"):
        outs.add(tmp_path / "hard.png", option="-o/--output")  # a hard link is the same file
    assert tone.read_bytes() == tone_bytes


def test_commit_writes_every_output_at_the_end(tmp_path):
    outs = Outputs()
    color = outs.add(tmp_path / "out.png", option="-o/--output")
    aov = outs.add(tmp_path / "out.exr", option="--aov", formats=(".exr",))
    with outs.commit():
        io.write_image(outs.stage(color), IMG)
        assert not color.exists()  # nothing reaches a target before the end
        io.write_channels(outs.stage(aov), {"x": IMG[..., 0]})
        # One staged temp per output: the io writer writes into it, no temp of a temp.
        assert len([n for n in listing(tmp_path) if n.startswith(".")]) == 2
        assert outs.stage(color) == outs.stage(color)
    assert listing(tmp_path) == ["out.exr", "out.png"]
    np.testing.assert_allclose(io.read_image(color), IMG, atol=1 / 255)
    assert list(io.read_channels(aov)) == ["x"]


def test_failure_touches_no_target_and_leaves_no_temp(tmp_path):
    old = tmp_path / "out.png"
    io.write_image(old, IMG * 0)
    old_bytes = old.read_bytes()
    outs = Outputs()
    color = outs.add(old, option="-o/--output")
    aov = outs.add(tmp_path / "out.exr", option="--aov", formats=(".exr",))
    with pytest.raises(RuntimeError, match="boom"), outs.commit():
        io.write_image(outs.stage(color), IMG)
        io.write_channels(outs.stage(aov), {"x": IMG[..., 0]})
        raise RuntimeError("boom")
    assert listing(tmp_path) == ["out.png"]
    assert old.read_bytes() == old_bytes


def test_failing_writer_inside_commit_leaves_nothing(tmp_path):
    outs = Outputs()
    color = outs.add(tmp_path / "out.png", option="-o/--output")
    aov = outs.add(tmp_path / "out.exr", option="--aov", formats=(".exr",))
    with pytest.raises(ImageIOError, match="NaN"):
        with outs.commit():
            io.write_image(outs.stage(color), IMG)
            io.write_channels(outs.stage(aov), {"x": np.full((2, 2), np.nan, np.float32)})
    assert listing(tmp_path) == []


def test_output_staged_but_never_written_is_an_error(tmp_path):
    outs = Outputs()
    a = outs.add(tmp_path / "a.png", option="-o/--output")
    b = outs.add(tmp_path / "b.png", option="--other")
    with pytest.raises(OutputError, match=r"^--other: nothing was written for"), outs.commit():
        io.write_image(outs.stage(a), IMG)
        outs.stage(b)
    assert listing(tmp_path) == []


def test_stage_needs_add_and_commit(tmp_path):
    outs = Outputs()
    with pytest.raises(RuntimeError, match="not declared"):
        outs.stage(tmp_path / "a.png")
    outs.add(tmp_path / "a.png", option="-o")
    with pytest.raises(RuntimeError, match="inside"):
        outs.stage(tmp_path / "a.png")


def test_staged_temp_keeps_the_extension_and_our_naming(tmp_path):
    outs = Outputs()
    target = outs.add(tmp_path / "cow.tif", option="-o")
    with pytest.raises(KeyboardInterrupt), outs.commit():
        tmp = outs.stage(target)
        assert tmp.suffix == ".tif" and tmp.parent == tmp_path
        assert io.clean_stale_temps.__module__.endswith("_atomic")
        from tonekit.io._atomic import is_temp_name

        assert is_temp_name(tmp.name) and tmp.name.startswith(".cow.tonekit-")
        raise KeyboardInterrupt
    assert listing(tmp_path) == []
