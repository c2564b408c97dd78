"""A .blend of Blender's cube (flat shaded, 2 units) and a camera that orbits it.

    python make_shot.py -- shot.blend [W H FRAMES]     (Blender as a Python module: pip install bpy)

The camera keeps its target (a Track To constraint on an empty at the cube's centre) and
moves from 20 to 70 degrees around it over the frames, 7 units out and 4 up; Blender's
default lens (50 mm on a 36 mm sensor, AUTO fit). tonekit's tests make the shot with it,
then render its passes with tonekit's own ``tonekit_passes.py``.
"""

import math
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
out = args[0]
width, height, frames = (int(v) for v in (args[1:4] if len(args) >= 4 else (96, 64, 3)))
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
bpy.ops.mesh.primitive_cube_add(size=2.0)
for polygon in bpy.context.active_object.data.polygons:
    polygon.use_smooth = False
data = bpy.data.cameras.new("cam")
cam = bpy.data.objects.new("cam", data)
scene.collection.objects.link(cam)
scene.camera = cam
data.sensor_fit, data.lens, data.sensor_width = "AUTO", 50.0, 36.0
scene.render.resolution_x, scene.render.resolution_y = width, height
scene.render.resolution_percentage = 100
scene.frame_start, scene.frame_end = 1, frames
target = bpy.data.objects.new("target", None)
scene.collection.objects.link(target)
track = cam.constraints.new("TRACK_TO")
track.target, track.track_axis, track.up_axis = target, "TRACK_NEGATIVE_Z", "UP_Y"
for frame, angle in ((1, 20.0), (frames, 70.0)):
    a = math.radians(angle)
    cam.location = (7.0 * math.cos(a), -7.0 * math.sin(a), 4.0)
    cam.keyframe_insert("location", frame=frame)
bpy.ops.wm.save_as_mainfile(filepath=out)
