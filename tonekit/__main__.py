"""``python -m tonekit``: the ``tonekit`` command line.

A folder named ``tonekit`` in the working directory (a checkout's parent, an output
folder) is a namespace package to Python, and ``python -m`` puts the working directory
first on ``sys.path``. A regular install still wins (a package with an ``__init__.py``
anywhere on the path beats a namespace portion), but an editable install is found by a
meta-path finder that runs after every path entry, so ``tonekit`` became that empty
namespace and ``from tonekit import __version__`` failed. This file is always the real
package's (the finder found it), so when ``tonekit`` is a namespace the real package is
loaded from here in its place before the command line is imported.
"""

import importlib.util
import os
import sys


def _real_package() -> None:
    module = sys.modules.get("tonekit")
    if module is not None and getattr(module, "__file__", None):
        return  # the package itself, as it should be
    here = os.path.dirname(os.path.abspath(__file__))
    spec = importlib.util.spec_from_file_location(
        "tonekit", os.path.join(here, "__init__.py"), submodule_search_locations=[here]
    )
    package = importlib.util.module_from_spec(spec)
    sys.modules["tonekit"] = package
    spec.loader.exec_module(package)


_real_package()

from tonekit.cli import main  # noqa: E402 - after the package is the real one

main()
