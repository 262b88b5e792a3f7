# fixture.py — the closed form of the export test fixture (tests/export/fixture.c),
# for the Python checks that read our outputs with tools no one here wrote:
#   L(d, z) = ((1.25 + d_x)·s, (1.25 + d_y)·s/2, (1.25 + d_z)·2s), s = 1 + z/2,
# with d the WORLD direction; probes are stored in the rig frame, which a
# rotation of 30° about +y takes to the world.
import math

C, S = math.cos(math.radians(30)), math.sin(math.radians(30))


def rig_to_world(d):
    return (C * d[0] + S * d[2], d[1], -S * d[0] + C * d[2])


def radiance(d, z):
    s = 1 + 0.5 * z
    return ((1.25 + d[0]) * s, (1.25 + d[1]) * s * 0.5, (1.25 + d[2]) * s * 2)


def latlong_direction(x, y, w, h):
    """OpenEXR's ImfEnvmap orientation, pixel centres at (x+0.5)/W."""
    u, v = (x + 0.5) / w, (y + 0.5) / h
    lon, lat = math.pi - 2 * math.pi * u, math.pi * (0.5 - v)
    return (math.sin(lon) * math.cos(lat), math.sin(lat), math.cos(lon) * math.cos(lat))
