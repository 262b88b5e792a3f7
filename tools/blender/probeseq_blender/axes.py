"""axes.py — probeseq's y-up world into Blender's z-up world.

probeseq's world frame is right-handed with +y up (spec/conventions.md §2);
Blender's is right-handed with +z up. The turn between them is +90° about
+x: (x, y, z)_probeseq -> (x, -z, y)_Blender. Exports stay y-up (as Houdini
expects); everything the add-on places goes through here.

A latlong in OpenEXR's orientation (what `pseq export exr` writes) looks
along probeseq's +z at its centre column and has +x a quarter to the left
(spec/conventions.md §4). Cycles' equirectangular lookup centres +X and puts
+Y a quarter to the left. probeseq's +z is Blender's -Y, so the direction
Blender asks for must be turned +90° about Z before the lookup: -Y -> +X,
+X -> +Y. That is WORLD_MAPPING_Z_DEG (tests/blender/probe-per-frame.sh
checks it against `pseq render --mode single`).
"""
import math

WORLD_MAPPING_Z_DEG = 90.0
# Blender Euler rotation (radians, XYZ) that stands a y-up object upright.
Y_UP_TO_Z_UP_EULER = (math.pi / 2, 0.0, 0.0)


def to_blender(p):
    """A point or direction of probeseq's world in Blender's world."""
    x, y, z = p
    return (x, -z, y)


def from_blender(p):
    """A point or direction of Blender's world in probeseq's world."""
    x, y, z = p
    return (x, z, -y)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
