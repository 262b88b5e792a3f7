"""probe_per_frame.py — the paper's Fig. 7 set-up, traditional IBL that
follows an object: the world's environment texture switched at every frame
to the probe nearest the object (the slice whose z is nearest the object's
centre projected on the capture axis, as `pseq render --mode single` with
light.near_object chooses it).

The probes are `pseq export exr --volume FILE -o DIR/probe.%04d.exr` (one
latlong per slice, named by the slice's frame), loaded as one image
sequence; the probe shown is chosen by keyframes on the texture's
frame_offset with constant interpolation, so it is saved in the .blend and
renders headless (blender -b file.blend -a) without the add-on. Moving the
object afterwards needs the operator run again."""
import os
import re

import bpy

from . import axes, lights_file, world


def probe_file(pattern, frame):
    """The file of probe `frame` for a printf pattern (probe.%04d.exr)."""
    return pattern % frame


def setup(scene, target, data, pattern, strength=1.0):
    """World and keyframes for scene frames frame_start..frame_end; returns
    the slice index chosen at each frame. OSError naming the file when a
    probe is missing."""
    if not re.search(r"%0?\d*d", pattern):
        raise ValueError(f"{pattern}: not a printf pattern such as probe.%04d.exr")
    slices = data["slices"]
    first = probe_file(pattern, slices[0]["frame"])
    if not os.path.exists(first):
        raise OSError(f"{first}: no such probe (export them with pseq export exr --volume FILE -o {pattern})")
    image = world.load_image(first)
    image.source = "SEQUENCE"
    env = world.build(scene, image, strength)
    user = env.image_user
    user.frame_start = scene.frame_start
    user.frame_duration = max(s["frame"] for s in slices) + scene.frame_end + 1
    user.use_cyclic = False
    user.use_auto_refresh = True
    chosen = []
    current = scene.frame_current
    for f in range(scene.frame_start, scene.frame_end + 1):
        scene.frame_set(f)
        centre = axes.from_blender(tuple(target.matrix_world.translation))
        k = lights_file.nearest_slice(data, centre)
        path = probe_file(pattern, slices[k]["frame"])
        if not os.path.exists(path):
            raise OSError(f"{path}: no such probe")
        # Blender shows file number (f - frame_start + 1) + frame_offset
        user.frame_offset = slices[k]["frame"] - (f - user.frame_start + 1)
        user.keyframe_insert("frame_offset", frame=f)
        chosen.append(k)
    action = scene.world.node_tree.animation_data.action
    for curve in action.fcurves:
        for point in curve.keyframe_points:
            point.interpolation = "CONSTANT"
    scene.frame_set(current)
    return chosen
