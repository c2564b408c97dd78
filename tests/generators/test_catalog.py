"""The generator catalog knows which module registers each generator, and imports only it."""

from __future__ import annotations

import subprocess
import sys
import textwrap

from tonekit.generators import _catalog, _registry


def test_the_catalog_lists_exactly_what_each_module_registers():
    _catalog.load_all()
    registered: dict[str, set[str]] = {}
    for gen in _registry.all_generators():
        registered.setdefault(gen.func.__module__, set()).add(gen.name)
    assert registered == {m: set(names) for m, names in _catalog.MODULES.items()}
    assert _catalog.names() == _registry.names()


def _fresh(code: str) -> str:
    res = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, check=True
    )
    return res.stdout.strip()


def test_a_generator_imports_its_own_module_only():
    out = _fresh(
        """
        import sys
        from tonekit import generators
        assert not any(m.startswith("scipy") for m in sys.modules)
        assert "hatching" in generators.names()  # from the table: nothing imported
        generators.generate("cel", (8, 16), rng=0)
        loaded = sorted(m for m in sys.modules if m.startswith("tonekit.generators."))
        print(" ".join(loaded), "scipy" in sys.modules, "cv2" in sys.modules)
        """
    )
    *modules, scipy, cv2 = out.split()
    assert "tonekit.generators.gradients" in modules
    assert not {"tonekit.generators.hatching", "tonekit.generators.stipple"} & set(modules)
    assert (scipy, cv2) == ("False", "False")


def test_errors_that_list_generators_list_all_of_them():
    """A TAM or an animation asked of a generator without one names every generator that has
    one, not only those imported so far."""
    out = _fresh(
        """
        from tonekit import generators
        for call in (lambda: generators.make_tam("cel", (16, 16)),
                     lambda: generators.generate("cel", (8, 8), frames=2)):
            try:
                call()
            except generators.ParameterError as exc:
                print(exc)
        """
    )
    tam, animated = out.splitlines()
    assert tam.endswith("generators with a TAM: hatching, stipple"), tam
    assert "dissolve" in animated and "noise" in animated, animated
