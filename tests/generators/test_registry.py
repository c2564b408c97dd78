"""The generator registry: schema, validation, lookup and suggestions."""

import numpy as np
import pytest
from tonekit.generators import ParameterError
from tonekit.generators._registry import Param, register

from tonekit import generators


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
    with pytest.raises(ParameterError, match=r"width: expected a value in \[0, 4\], got 9.0"):
        p.parse("9")
    with pytest.raises(ParameterError, match="width: expected a number, got 'wide'"):
        p.parse("wide")
    b = Param("wrap", "bool", True, "tile")
    assert b.parse("off") is False and b.parse("Yes") is True
    c = Param("mode", "choice", "a", "mode", choices=("a", "b"))
    with pytest.raises(ParameterError, match="mode: expected one of 'a', 'b', got 'c'"):
        c.parse("c")
    col = Param("ink", "color", (0, 0, 0), "ink")
    assert col.parse("#ff0000") == (1.0, 0.0, 0.0)
    assert col.parse("0,0.5,1") == (0.0, 0.5, 1.0)
    with pytest.raises(ParameterError, match="ink"):
        col.parse("#ff00")
    fl = Param("stops", "floats", (0.0, 1.0), "stops", low=0, high=1)
    assert fl.parse("0, 0.25,1") == (0.0, 0.25, 1.0)
    with pytest.raises(ParameterError, match=r"stops\[1\]"):
        fl.parse("0,2")


def test_register_checks_signature_against_schema():
    with pytest.raises(ValueError, match="do not match"):

        @register("broken_for_test", params=[Param("a", "int", 1, "a")], summary="s", category="c")
        def broken(shape, *, b=1, rng=None):
            return np.zeros((*shape, 4), np.float32)

    assert "broken_for_test" not in generators.names()
