"""All the outputs of one run, checked before any work and committed together, or none.

A command that writes several files (``-o`` and ``--aov``, a plot beside a
report) declares them up front with :meth:`Outputs.add`, which checks each path
before anything expensive runs: its folder exists and is writable, tonekit can
write its extension, and it is neither another output of the run nor one of
its inputs. The files are then written inside :meth:`Outputs.commit` to staged
temporary siblings (:meth:`Outputs.stage`); when the block succeeds every
staged file is renamed onto its target, and when anything fails every staged
file is removed and no target is touched.

Examples
--------
>>> import numpy as np, tempfile, pathlib
>>> from tonekit import io
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> outs = Outputs(inputs={"--texture": folder / "tone.png"})
>>> color = outs.add(folder / "out.png", option="-o/--output")
>>> aov = outs.add(folder / "out.exr", option="--aov", formats=(".exr",))
>>> with outs.commit():
...     io.write_image(outs.stage(color), np.zeros((2, 2, 3), np.float32))
...     io.write_channels(outs.stage(aov), {"x": np.zeros((2, 2), np.float32)})
>>> sorted(p.name for p in folder.iterdir())
['out.exr', 'out.png']
>>> outs.add(folder / "tone.png", option="-o/--output")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
tonekit.errors.OutputError: -o/--output: '...tone.png' is also the --texture input; ...
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

from tonekit import io
from tonekit.errors import OutputError
from tonekit.io._atomic import (
    clean_leftovers,
    discard_temp,
    finish_temp,
    install_signal_cleanup,
    make_temp,
)

__all__ = [
    "OutputError",
    "Outputs",
    "clean_leftovers",
    "image_formats",
    "install_signal_cleanup",
]


def image_formats() -> tuple[str, ...]:
    """Extensions :mod:`tonekit.io` writes images and sequences to (the default of ``add``)."""
    return (*io.WRITE_FORMATS, ".mp4")


def _key(path: Path) -> Path:
    """The identity of a path for clash checks: absolute, symlinks and '..' resolved."""
    return Path(os.path.realpath(path))


def _same(a: Path, b: Path) -> bool:
    if _key(a) == _key(b):
        return True
    try:
        return os.path.samefile(a, b)  # hard links, bind mounts, case-insensitive systems
    except OSError:
        return False


def _shown(path: Path) -> str:
    return str(path)


class Outputs:
    """The output files of one run (see the module docstring for the whole protocol).

    Parameters
    ----------
    inputs : mapping of option name -> input path
        The files the run reads (``{"--texture": "tone.png", "MODEL": "cow.obj"}``); an
        output that is one of them is refused, whatever the spelling of its path.
        Entries that are not file paths (``builtin:sphere``, None) are ignored.
    """

    def __init__(self, *, inputs: Mapping[str, str | os.PathLike | None] | None = None):
        self._inputs: list[tuple[str, Path]] = []
        for option, value in (inputs or {}).items():
            if value is None or (
                isinstance(value, str) and (not value or value.startswith("builtin:"))
            ):
                continue  # built-in models are not files
            self._inputs.append((option, Path(value)))
        self._targets: dict[Path, tuple[str, Path]] = {}  # key -> (option, path as given)
        self._staged: dict[Path, Path] = {}  # key -> staged temp
        self._committing = False

    def __iter__(self) -> Iterator[Path]:
        """The target paths, in the order they were added."""
        return iter(path for _, path in self._targets.values())

    def __len__(self) -> int:
        return len(self._targets)

    def add(
        self, path: str | os.PathLike, *, option: str, formats: Sequence[str] | None = None
    ) -> Path:
        """Declare an output of the run and check it now, before any work; returns it as a Path.

        Parameters
        ----------
        path : the output file.
        option : the CLI option (or argument) it came from, named in every error.
        formats : extensions allowed for this output (lower case, with the dot); default
            :func:`image_formats`. A caller writing something else (a ``--plot`` through
            matplotlib: ``(".png", ".svg", ".pdf")``) passes its own list.

        Raises
        ------
        OutputError
            One line naming ``option`` and the path: the folder does not exist, is not a
            folder or is not writable; the path is a folder; the extension is not one of
            ``formats``; the path is another output of this run or one of its inputs.
        """
        if not isinstance(path, str | os.PathLike) or not str(path):
            raise OutputError(f"{option}: expected a file path, got {path!r}")
        target = Path(path)
        allowed = tuple(f.lower() for f in (image_formats() if formats is None else formats))
        ext = target.suffix.lower()
        if allowed and ext not in allowed:
            raise OutputError(
                f"{option}: cannot write '{_shown(target)}': unsupported extension "
                f"'{target.suffix or '(none)'}'; expected one of {', '.join(allowed)}"
            )
        folder = target.parent if str(target.parent) else Path(".")
        shown_folder = str(folder).rstrip("/") + "/"
        if not folder.exists():
            # A parent that is a file makes exists() False for every path below it.
            above = next((p for p in folder.parents if p.exists()), None)
            if above is not None and not above.is_dir():
                raise OutputError(
                    f"{option}: folder '{shown_folder}' cannot exist: '{above}' is a file"
                )
            raise OutputError(f"{option}: folder '{shown_folder}' does not exist")
        if not folder.is_dir():
            raise OutputError(f"{option}: '{shown_folder}' is a file, not a folder")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise OutputError(f"{option}: folder '{shown_folder}' is not writable")
        if target.is_dir():
            raise OutputError(f"{option}: '{_shown(target)}' is a folder, expected a file path")
        for other_option, other in self._inputs:
            if _same(target, other):
                raise OutputError(
                    f"{option}: '{_shown(target)}' is also the {other_option} input; "
                    "refusing to overwrite an input"
                )
        for key, (other_option, other) in self._targets.items():
            if key == _key(target) or _same(target, other):
                raise OutputError(
                    f"{option}: '{_shown(target)}' is also the {other_option} file; "
                    "each output needs its own path"
                )
        self._targets[_key(target)] = (option, target)
        return target

    def stage(self, path: str | os.PathLike) -> Path:
        """The temporary sibling to write ``path``'s content to, inside :meth:`commit`.

        The temp keeps ``path``'s extension (writers choose the format from it) and
        tonekit's temporary naming; the same path staged twice gives the same temp.
        :mod:`tonekit.io` writers write straight into it (no second temp).
        """
        key = _key(Path(path))
        if key not in self._targets:
            raise RuntimeError(f"Outputs.stage: '{path}' was not declared with Outputs.add")
        if not self._committing:
            raise RuntimeError("Outputs.stage must be called inside 'with outputs.commit():'")
        tmp = self._staged.get(key)
        if tmp is None:
            target = self._targets[key][1]
            # stale temps in the folder, and a killed run's temp of this very output at once
            clean_leftovers(target, fresh=False)
            try:
                tmp = make_temp(target)
            except OSError as exc:
                option = self._targets[key][0]
                raise OutputError(
                    f"{option}: cannot create a file next to '{target}': {exc.strerror}"
                ) from None
            self._staged[key] = tmp
        return tmp

    @contextlib.contextmanager
    def commit(self) -> Iterator[Outputs]:
        """Write the outputs inside the block; on success rename all onto their targets.

        Every staged temp is checked to be non-empty and then renamed onto its target
        (each rename atomic, all of them after the block). On any exception, including
        KeyboardInterrupt, every staged temp is removed and no target is touched.
        Outputs that were added but never staged are simply not written.
        """
        if self._committing:
            raise RuntimeError("Outputs.commit is already in progress")
        self._committing = True
        try:
            yield self
            for key, tmp in self._staged.items():
                option, target = self._targets[key]
                if not tmp.exists() or tmp.stat().st_size == 0:
                    raise OutputError(f"{option}: nothing was written for '{target}'")
            for key, tmp in list(self._staged.items()):
                option, target = self._targets[key]
                try:
                    finish_temp(tmp, target)
                except OSError as exc:
                    raise OutputError(
                        f"{option}: cannot write '{target}': {exc.strerror or exc}"
                    ) from None
                del self._staged[key]
        finally:
            for tmp in self._staged.values():
                discard_temp(tmp)
            self._staged.clear()
            self._committing = False
