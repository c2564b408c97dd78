"""The Examples sections of tonekit.analysis run and give what they show."""

import doctest
import importlib
import pkgutil

import pytest

import tonekit.analysis

MODULES = ["tonekit.analysis"] + [
    f"tonekit.analysis.{m.name}" for m in pkgutil.iter_modules(tonekit.analysis.__path__)
]


@pytest.mark.parametrize("name", MODULES)
def test_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
