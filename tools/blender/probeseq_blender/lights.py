"""lights.py — spatially varying light in Cycles without OSL: the compact
sources that `pseq render` triangulates from the probes become point lights
at their 3D positions, and the far field with them taken out becomes the
world (`pseq export lights FILE -o L.json --world far.exr`).

A source's radiant intensity I (radiance × m², per channel) is a Blender
point light of power 4π·max(I) watts and colour I / max(I): Cycles lights a
patch at distance d with irradiance P / (4π d²) (measured in Blender 3.4,
tests/blender/lights.sh), which is I / d²."""
import math

import bpy

from . import axes, world


def add(scene, data, collection=None):
    """Point lights for data["sources"] and, if the file names one, the far
    field as the world; returns the light objects."""
    collection = collection or scene.collection
    made = []
    for i, s in enumerate(data["sources"]):
        intensity = [max(0.0, c) for c in s["intensity"]]
        peak = max(intensity)
        if not peak > 0:
            continue
        light = bpy.data.lights.new(f"probeseq source {i}", "POINT")
        light.energy = 4 * math.pi * peak
        light.color = [c / peak for c in intensity]
        light.shadow_soft_size = s["radius_m"]
        obj = bpy.data.objects.new(light.name, light)
        obj.location = axes.to_blender(s["position"])
        collection.objects.link(obj)
        made.append(obj)
    if data.get("world"):
        world.build(scene, world.load_image(data["world"]))
    return made
