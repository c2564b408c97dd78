"""The generator registry: schema, validation, lookup and suggestions."""

import inspect

import numpy as np
import pytest
from tonekit.generators import ParameterError
from tonekit.generators._registry import Param, defaults_from, register

from tonekit import generators
from tonekit.core.params import ParamError


def test_every_generator_follows_the_texture_contract():
    assert len(generators.names()) >= 10
    for gen in generators.all_generators():
        tex = gen((8, 16), rng=0)
        assert tex.shape == (8, 16, 4), gen.name
        assert tex.dtype == np.float32, gen.name
        assert np.isfinite(tex).all() and tex.min() >= 0 and tex.max() <= 1, gen.name


def test_every_generator_is_deterministic_and_documented():
    for gen in generators.all_generators():
        a = gen((8, 16), rng=7)
        b = gen((8, 16), rng=7)
        assert a.tobytes() == b.tobytes(), gen.name
        assert gen.summary and all(p.doc for p in gen.params), gen.name


def test_animated_generators_return_frames():
    animated = [g for g in generators.all_generators() if g.animated]
    for gen in animated:
        seq = gen((8, 16), rng=0, frames=3)
        assert seq.shape == (3, 8, 16, 4) and seq.dtype == np.float32, gen.name


def test_unknown_generator_suggests_the_closest():
    name = generators.names()[0]
    with pytest.raises(ParameterError, match=f"did you mean '{name}'"):
        generators.get(name[:-1] + "q")


def test_unknown_parameter_lists_valid_ones():
    gen = generators.all_generators()[0]
    with pytest.raises(ParameterError, match="unknown parameter 'bogus'.*valid: "):
        gen((8, 8), bogus=1)


def test_frames_on_a_static_generator_is_an_error():
    static = next(g for g in generators.all_generators() if not g.animated)
    with pytest.raises(ParameterError, match="not animated"):
        static((8, 8), frames=2)


@pytest.mark.parametrize("shape", [(0, 8), (8,), "8x8", (8.0, 8), (100000, 100000)])
def test_bad_shapes(shape):
    with pytest.raises(ParameterError, match="shape"):
        generators.generate(generators.names()[0], shape)


@pytest.mark.parametrize("rng", [-1, 1.5, "seed"])
def test_bad_rng(rng):
    for gen in generators.all_generators():
        with pytest.raises(ParameterError, match="rng"):
            gen((4, 4), rng=rng)


def test_param_validation_and_parsing():
    p = Param("width", "float", 1.0, "stroke width", low=0.0, high=4.0)
    assert p.parse("2.5") == 2.5
    with pytest.raises(ParamError, match=r"width: expected a value in \[0, 4\], got 9.0"):
        p.parse("9")
    with pytest.raises(ParamError, match="width: expected a number, got 'wide'"):
        p.parse("wide")
    b = Param("wrap", "bool", True, "tile")
    assert b.parse("off") is False and b.parse("Yes") is True
    c = Param("mode", "choice", "a", "mode", choices=("a", "b"))
    with pytest.raises(ParamError, match=r"mode: unknown value 'c' \(valid: a, b\)"):
        c.parse("c")
    col = Param("ink", "color", (0, 0, 0), "ink")
    assert col.parse("#ff0000") == (1.0, 0.0, 0.0)
    assert col.parse("0,0.5,1") == (0.0, 0.5, 1.0)
    with pytest.raises(ParamError, match="ink"):
        col.parse("#ff00")
    fl = Param("stops", "floats", (0.0, 1.0), "stops", low=0, high=1)
    assert fl.parse("0, 0.25,1") == (0.0, 0.25, 1.0)
    with pytest.raises(ParamError, match=r"stops\[1\]"):
        fl.parse("0,2")


def test_a_generator_refuses_values_with_its_own_error_naming_the_parameter():
    gen = generators.get("hatching")
    with pytest.raises(ParameterError) as info:
        gen((8, 16), width=100.0)
    assert (info.value.name, info.value.reason) == (
        "width",
        "expected a value in [0.25, 32], got 100.0",
    )
    with pytest.raises(ParameterError, match="did you mean 'width'") as info:
        gen.param("widht")
    assert info.value.name == "widht"


def test_register_checks_signature_against_schema():
    with pytest.raises(ValueError, match="do not match"):

        @register("broken_for_test", params=[Param("a", "int", 1, "a")], summary="s", category="c")
        def broken(shape, *, b, rng=None):
            return np.zeros((*shape, 4), np.float32)

    assert "broken_for_test" not in generators.names()


def test_a_default_written_in_a_signature_is_refused():
    # The Param table holds a generator's defaults; a second copy in the signature is a bug
    # waiting (the two drift), so registration refuses it.
    with pytest.raises(ValueError, match="default of 'a' is written in the signature"):

        @register("copied_for_test", params=[Param("a", "int", 1, "a")], summary="s", category="c")
        def copied(shape, *, a=1, rng=None):
            return np.zeros((*shape, 4), np.float32)

    assert "copied_for_test" not in generators.names()
    with pytest.raises(ValueError, match="default of 'a' is written in the signature"):

        @defaults_from([Param("a", "int", 1, "a")])
        def helper(shape, *, a=2):
            return a


def test_signatures_show_the_table_defaults():
    import inspect

    for gen in generators.all_generators():
        sig = inspect.signature(gen.func)
        for p in gen.params:
            assert sig.parameters[p.name].default == p.default, (gen.name, p.name)
        if gen.tam is not None:
            sig = inspect.signature(gen.tam.build)
            for p in gen.tam.params:
                assert sig.parameters[p.name].default == p.default, (gen.name, p.name)


def _declared_params(module) -> dict:
    """Every Param a generators module declares: its generators' (and TAMs'), and those
    at module level (alone or in a list)."""
    found = []
    for gen in generators.all_generators():
        if gen.func.__module__ == module.__name__:
            found += [*gen.params, *(gen.tam.params if gen.tam else ())]
    for value in vars(module).values():
        found += [p for p in (value if isinstance(value, list | tuple) else [value])]
    out = {}
    for p in found:
        if isinstance(p, Param):
            out.setdefault(p.name, []).append(p.default)
    return out


def test_no_generator_function_restates_a_parameter_default():
    # A keyword default written in a generators module for a name one of that module's
    # Param tables declares, with the same value, is a second copy of the default (hatching's
    # were written four times). Functions take them from the table: @defaults_from.
    import ast
    import importlib
    import pkgutil

    import tonekit.generators as package

    copies = []
    for info in pkgutil.iter_modules(package.__path__):
        module = importlib.import_module(f"{package.__name__}.{info.name}")
        declared = _declared_params(module)
        tree = ast.parse(inspect.getsource(module))
        for node in ast.walk(tree):
            if not isinstance(node, ast.FunctionDef):
                continue
            args = node.args
            pairs = list(zip(args.kwonlyargs, args.kw_defaults, strict=True))
            positional = args.args[len(args.args) - len(args.defaults) :]
            pairs += list(zip(positional, args.defaults, strict=True))
            for arg, default in pairs:
                if default is None or arg.arg not in declared:
                    continue
                value = eval(
                    compile(ast.Expression(default), module.__name__, "eval"), vars(module)
                )
                if value in declared[arg.arg]:
                    copies.append(f"{module.__name__}.{node.name}: {arg.arg}={value!r}")
    assert not copies, "defaults written again (use @defaults_from):\n" + "\n".join(copies)
