"""Scenes: several objects, each with its own model, look and transform, under lights that
cast shadows, seen by one camera.

A scene file (TOML) lists ``[[objects]]`` (a model, a preset for its look, texture and
settings, ``[objects.look]`` overrides, a transform, looks for its model's materials),
``[[lights]]`` (a preset's lights, plus ``shadows``), an optional ``[camera]`` (default:
every object framed), ``[render]`` (size, background, samples, time, outline, shadow map
size) and ``[animation]``:

>>> scene = SceneFile.from_text('''
... [[objects]]
... name = "ball"
... model = "builtin:sphere"
... preset = "classic_toon"
... translate = [0.0, 1.2, 0.0]
... [[objects]]
... name = "ground"
... model = "builtin:plane"
... rotate_deg = [-90.0, 0.0, 0.0]
... scale = 3.0
... [[lights]]
... direction = [-0.5, 1.0, 0.4]
... shadows = true
... ''')
>>> [o.name for o in scene.objects], scene.light_specs[0]["shadows"]
(['ball', 'ground'], True)

- :class:`SceneFile` (:func:`load_scene_file`): the validated file; every error a
  :class:`SceneError` naming the key by its table path.
- :func:`resolve_path`: the one resolution of the paths a scene names, relative to the
  file, confined to a ``root`` when the caller gives one (:class:`OutsideRootError`).
- :class:`LoadedScene` (:meth:`SceneFile.load`): models and textures loaded, the objects
  as :class:`tonekit.renderer.Drawable` items; :meth:`LoadedScene.render` draws a frame.
"""

from .errors import OutsideRootError, SceneError
from .loaded import LoadedObject, LoadedScene, ObjectPart, load_scene
from .paths import resolve_path
from .scenefile import (
    MaterialLook,
    SceneFile,
    SceneObject,
    SceneRender,
    euler_xyz,
    load_scene_file,
)
from .schema import OBJECT_KEYS, SCENE_LIGHT_KEYS, SCENE_SCHEMA

__all__ = [
    "OBJECT_KEYS",
    "SCENE_LIGHT_KEYS",
    "SCENE_SCHEMA",
    "LoadedObject",
    "LoadedScene",
    "MaterialLook",
    "ObjectPart",
    "OutsideRootError",
    "SceneRender",
    "SceneError",
    "SceneFile",
    "SceneObject",
    "euler_xyz",
    "load_scene",
    "load_scene_file",
    "resolve_path",
]
