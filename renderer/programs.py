"""GLSL programs: assemble, compile with readable errors, cache by define set, set uniforms.

A program is identified by its vertex file, fragment file and *define set*
(a ``frozenset`` of ``(name, value)`` pairs). Every program declares which
uniforms its define set **requires** and which are **optional**:

- after linking, a required uniform the driver does not report (misspelt in the
  shader, or optimised out because the shader never uses it) is a
  :class:`ShaderError` -- a silently ignored parameter is a bug;
- :meth:`Program.set` raises for a name that is neither required nor optional,
  and for a required uniform left out of the values; optional uniforms absent
  from the linked program are skipped, by declaration, not by accident.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

import moderngl
import numpy as np

from .errors import ShaderError
from .preprocess import ShaderSource, parse_log, preprocess
from .uniforms import OUTPUT_UNIFORMS, UNIFORMS

#: Uniforms declared as arrays: the driver may trim one to the elements a program uses, down
#: to one (a scene's second shadow light, unread by a key-light-only tone).
_ARRAYS = frozenset(
    name for table in (UNIFORMS, OUTPUT_UNIFORMS) for name, u in table.items() if "[" in u.glsl
)

DefineSet = frozenset  # frozenset[tuple[str, object]]

#: Stage headers in moderngl's compile error text.
_STAGE = re.compile(r"^(vertex_shader|fragment_shader|geometry_shader)\s*$")


def define_set(defines: Mapping[str, object] | Iterable[str]) -> DefineSet:
    """Normalise ``{"A": None, "N": 4}`` or ``["A", "B"]`` to a hashable define set."""
    if isinstance(defines, Mapping):
        items = defines.items()
    else:
        items = ((name, None) for name in defines)
    return frozenset((str(k), None if v is None else str(v)) for k, v in items)


def compile_error_message(
    log: str, sources: Mapping[str, ShaderSource], *, defines: DefineSet, radius: int = 3
) -> str:
    """Readable message for a moderngl compile/link error: stage, file:line, numbered lines."""
    stage = None
    by_stage: dict[str, list[str]] = {}
    for line in log.splitlines():
        m = _STAGE.match(line.strip())
        if m:
            stage = m.group(1)
            continue
        if stage and line.strip() and not set(line.strip()) <= {"="}:
            by_stage.setdefault(stage, []).append(line)
    parts = []
    for stage_name, lines in by_stage.items():
        src = sources.get(stage_name)
        for lineno, message in parse_log("\n".join(lines)):
            if src is None:
                parts.append(f"{stage_name}: line {lineno}: {message}")
                continue
            file, fline = src.origin(lineno)
            parts.append(
                f"{stage_name} ({src.name}) {file}:{fline}: {message}\n"
                f"{src.context(lineno, radius=radius)}"
            )
    if not parts:  # a link error, or a log format we do not parse: keep it verbatim
        parts.append(log.strip())
    flags = " ".join(sorted(k if v is None else f"{k}={v}" for k, v in defines)) or "(none)"
    return "GLSL program failed\n" + "\n".join(parts) + f"\ndefines: {flags}"


def _as_float32(value) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if not np.isfinite(arr).all():
        raise ShaderError(f"uniform value {value!r} is not finite")
    return arr.astype(np.float32)


@dataclass
class UniformSpec:
    """Uniform names a define set requires and tolerates."""

    required: frozenset[str]
    optional: frozenset[str] = frozenset()


class Program:
    """A linked moderngl program plus its uniform contract. ``release()`` is idempotent."""

    def __init__(self, mglo: moderngl.Program, spec: UniformSpec, key, sources):
        self.mglo = mglo
        self.spec = spec
        self.key = key
        self.sources = sources
        self._released = False
        active = {name for name in mglo if isinstance(mglo[name], moderngl.Uniform)}
        missing = spec.required - active
        if missing:
            raise ShaderError(
                f"program {key[0]}+{key[1]} lacks required uniform(s) {sorted(missing)} "
                f"(misspelt or optimised out); defines: {sorted(k for k, _ in key[2])}"
            )
        self.active = frozenset(active)

    def set(self, values: Mapping[str, object]) -> None:
        """Write uniforms. Every required uniform must be given; unknown names raise."""
        allowed = self.spec.required | self.spec.optional
        unknown = set(values) - allowed
        if unknown:
            raise ShaderError(f"uniform(s) {sorted(unknown)} are not declared for this program")
        missing = self.spec.required - set(values)
        if missing:
            raise ShaderError(f"required uniform(s) {sorted(missing)} not given")
        for name, value in values.items():
            if name not in self.active:
                continue  # optional, declared as such, and not used by this define set
            write_uniform(self.mglo[name], value, array=name in _ARRAYS)

    def release(self) -> None:
        if not self._released:
            self._released = True
            self.mglo.release()


def write_uniform(uniform: moderngl.Uniform, value, *, array: bool = False) -> None:
    """Write a Python/NumPy value; matrices are given row-major (NumPy) and sent column-major.
    ``array``: the uniform is declared as an array (its active length may be 1)."""
    fmt = uniform.fmt or ""
    if fmt.endswith("i") or fmt.endswith("I") or fmt.endswith("?"):
        arr = np.asarray(value, dtype=np.int64).astype(np.int32)
        dim = uniform.dimension
    else:
        arr = _as_float32(value)
        dim = uniform.dimension
        if dim in (9, 16) and arr.shape[-2:] in ((3, 3), (4, 4)):
            arr = np.swapaxes(arr, -1, -2)  # GL wants column-major
    flat = arr.reshape(-1)
    count = uniform.array_length * dim
    if flat.size < count:
        # Arrays may be given shorter than declared (unused lights): pad with zeros.
        flat = np.concatenate([flat, np.zeros(count - flat.size, dtype=flat.dtype)])
    elif flat.size > count:
        if uniform.array_length == 1 and not array:
            raise ShaderError(f"uniform value of {flat.size} numbers for a {dim}-vector")
        flat = flat[:count]  # the driver trimmed the array to the elements the shader uses
    uniform.write(np.ascontiguousarray(flat).tobytes())


class ProgramCache:
    """Programs by (vertex file, fragment file, define set). Releases them all in ``release()``."""

    def __init__(self, ctx: moderngl.Context, *, loader=None):
        self.ctx = ctx
        self.loader = loader
        self._programs: dict[tuple, Program] = {}

    def __len__(self) -> int:
        return len(self._programs)

    def get(
        self,
        vertex: str,
        fragment: str,
        defines: Mapping[str, object] | Iterable[str],
        spec: UniformSpec | Callable[[DefineSet], UniformSpec],
        *,
        fragment_outputs: Mapping[str, int] | None = None,
    ) -> Program:
        dset = define_set(defines)
        key = (vertex, fragment, dset)
        prog = self._programs.get(key)
        if prog is None:
            prog = build_program(
                self.ctx,
                vertex,
                fragment,
                dset,
                spec if isinstance(spec, UniformSpec) else spec(dset),
                loader=self.loader,
                fragment_outputs=fragment_outputs,
            )
            self._programs[key] = prog
        return prog

    def release(self) -> None:
        for prog in self._programs.values():
            prog.release()
        self._programs.clear()


def build_program(
    ctx: moderngl.Context,
    vertex: str,
    fragment: str,
    defines: DefineSet,
    spec: UniformSpec,
    *,
    loader=None,
    fragment_outputs: Mapping[str, int] | None = None,
) -> Program:
    """Preprocess, compile and link one program; :class:`ShaderError` with context on failure."""
    define_map = dict(defines)
    sources = {
        "vertex_shader": preprocess(vertex, defines=define_map, loader=loader),
        "fragment_shader": preprocess(fragment, defines=define_map, loader=loader),
    }
    try:
        mglo = ctx.program(
            vertex_shader=sources["vertex_shader"].text,
            fragment_shader=sources["fragment_shader"].text,
            fragment_outputs=dict(fragment_outputs or {}),
        )
    except moderngl.Error as exc:
        raise ShaderError(compile_error_message(str(exc), sources, defines=defines)) from None
    try:
        return Program(mglo, spec, (vertex, fragment, defines), sources)
    except ShaderError:
        mglo.release()
        raise
