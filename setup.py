"""Package layout: the folders ``generators/``, ``renderer/`` and ``gallery/`` sit at the
repository's top level (the layout shows the architecture) but install as
``tonekit.generators``, ``tonekit.renderer`` and ``tonekit.gallery``, so tonekit never
claims a generic top-level name in a user's environment. Everything else is in
pyproject.toml."""

from setuptools import find_packages, setup

#: Top-level folder -> the import name it installs under.
MAPPED = {
    "generators": "tonekit.generators",
    "renderer": "tonekit.renderer",
    "gallery": "tonekit.gallery",
}

packages = find_packages(include=["tonekit", "tonekit.*"])
package_dir = {"tonekit": "tonekit"}
for folder, name in MAPPED.items():
    package_dir[name] = folder
    packages.append(name)
    packages += [f"{name}.{sub}" for sub in find_packages(where=folder)]

setup(packages=packages, package_dir=package_dir)
