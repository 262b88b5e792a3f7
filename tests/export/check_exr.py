# check_exr.py — checks of `pseq export exr` output with OpenImageIO (a
# library no one here wrote), against the closed form of the test fixture
# (fixture.py).
#
#   check_exr.py env FILE SUBIMAGE Z TOL     environment() at known directions
#   check_exr.py pixels FILE SUBIMAGE Z TOL  every pixel at its centre (x+0.5)/W
#   check_exr.py attrs FILE SUBIMAGE FRAME   envmap, position, orientation, frame, time
#   check_exr.py disc FILE MAPPING Z RMAX TOL  angular or mirror-ball pixels inside
#                                              radius RMAX of the disc, by their own formulas
import math
import os
import random
import sys

import OpenImageIO as oiio

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fixture import latlong_direction, radiance, rig_to_world  # noqa: E402


def normalize(v):
    n = math.sqrt(sum(x * x for x in v))
    return tuple(x / n for x in v)


def latlong_direction(x, y, w, h):
    # OpenEXR's ImfEnvmap orientation, pixel centres at (x+0.5)/W
    u, v = (x + 0.5) / w, (y + 0.5) / h
    lon, lat = math.pi - 2 * math.pi * u, math.pi * (0.5 - v)
    return (math.sin(lon) * math.cos(lat), math.sin(lat), math.cos(lon) * math.cos(lat))


def fail(msg):
    print("check_exr: " + msg, file=sys.stderr)
    sys.exit(1)


def env(path, sub, z, tol):
    ts = oiio.TextureSystem(False)
    opt = oiio.TextureOpt()
    opt.interpmode = oiio.InterpMode.Bilinear
    opt.mipmode = oiio.MipMode.NoMIP
    opt.subimage = sub
    dirs = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    rnd = random.Random(1)
    while len(dirs) < 200:
        v = (rnd.gauss(0, 1), rnd.gauss(0, 1), rnd.gauss(0, 1))
        dirs.append(normalize(v))
    worst = 0
    for d in dirs:
        got = ts.environment(path, opt, d, (0, 0, 0), (0, 0, 0), 3)
        want = radiance(rig_to_world(d), z)
        err = max(abs(g - w) / w for g, w in zip(got, want))
        if err > worst:
            worst, at = err, (d, got, want)
    if worst > tol:
        fail("%s: environment() off by %.4f (> %g) at %s: got %s, want %s" % (path, worst, tol, *at))
    print("%s: environment() within %.5f of the truth at %d directions" % (path, worst, len(dirs)))


def pixels(path, sub, z, tol):
    inp = oiio.ImageInput.open(path)
    if not inp or not inp.seek_subimage(sub, 0):
        fail("%s: cannot open subimage %d" % (path, sub))
    spec = inp.spec()
    px = inp.read_image("float")
    worst = 0
    for y in range(spec.height):
        for x in range(spec.width):
            want = radiance(rig_to_world(latlong_direction(x, y, spec.width, spec.height)), z)
            got = px[y, x]
            worst = max(worst, max(abs(g - w) / w for g, w in zip(got, want)))
    if worst > tol:
        fail("%s: pixels off by %.5f (> %g)" % (path, worst, tol))
    print("%s: %dx%d pixels within %.6f of the truth" % (path, spec.width, spec.height, worst))


def disc_direction(mapping, a, b):
    """Direction seen at disc position (a, b) (right, up; radius 1)."""
    r = math.hypot(a, b)
    if mapping == "angular":
        # Debevec's light probe gallery: r = acos(D_z) / (pi sqrt(D_x^2 + D_y^2))
        theta = math.pi * r
        if r == 0:
            return (0.0, 0.0, 1.0)
        return (a / r * math.sin(theta), b / r * math.sin(theta), math.cos(theta))
    # orthographic mirror ball seen from +z: the camera ray (0, 0, -1)
    # reflected about the normal (a, b, sqrt(1 - r^2))
    nz = math.sqrt(max(0.0, 1 - r * r))
    return (2 * a * nz, 2 * b * nz, 2 * nz * nz - 1)


def disc(path, mapping, z, rmax, tol):
    inp = oiio.ImageInput.open(path)
    if not inp:
        fail("%s: cannot open" % path)
    spec = inp.spec()
    if spec.getattribute("pseq:mapping") != mapping:
        fail("%s: pseq:mapping %s, want %s" % (path, spec.getattribute("pseq:mapping"), mapping))
    if spec.getattribute("textureformat") == "LatLong Environment":
        fail("%s: a %s image must not claim to be latlong" % (path, mapping))
    px = inp.read_image("float")
    worst, n = 0, 0
    for y in range(spec.height):
        for x in range(spec.width):
            a = 2 * (x + 0.5) / spec.width - 1
            b = 1 - 2 * (y + 0.5) / spec.height
            if math.hypot(a, b) > rmax:
                continue
            want = radiance(rig_to_world(disc_direction(mapping, a, b)), z)
            worst = max(worst, max(abs(g - w) / w for g, w in zip(px[y, x], want)))
            n += 1
    if worst > tol:
        fail("%s: %s pixels off by %.5f (> %g)" % (path, mapping, worst, tol))
    print("%s: %d %s pixels within %.5f of the truth" % (path, n, mapping, worst))


def attrs(path, sub, frame):
    inp = oiio.ImageInput.open(path)
    if not inp or not inp.seek_subimage(sub, 0):
        fail("%s: cannot open subimage %d" % (path, sub))
    s = inp.spec()
    k = frame - 100
    if s.getattribute("textureformat") != "LatLong Environment":
        fail("%s: not a latlong environment (envmap attribute)" % path)
    if s.getattribute("pseq:frame") != frame:
        fail("%s: pseq:frame %s, want %d" % (path, s.getattribute("pseq:frame"), frame))
    if s.getattribute("pseq:timeUs") != 40000.0 * k:
        fail("%s: pseq:timeUs %s" % (path, s.getattribute("pseq:timeUs")))
    z = 0.01 * k
    pos = s.getattribute("pseq:position")
    if max(abs(a - b) for a, b in zip(pos, (0.5 + z, 1.0, -2.0))) > 1e-12:
        fail("%s: pseq:position %s" % (path, pos))
    if abs(s.getattribute("pseq:axisZ") - z) > 1e-12:
        fail("%s: pseq:axisZ %s" % (path, s.getattribute("pseq:axisZ")))
    # Imath row vectors: world = rig · M, so the rig's +x row is where +x goes.
    m = s.getattribute("pseq:rigToWorld")
    for i, e in enumerate([(1, 0, 0), (0, 1, 0), (0, 0, 1)]):
        if max(abs(a - b) for a, b in zip(m[3 * i:3 * i + 3], rig_to_world(e))) > 1e-12:
            fail("%s: pseq:rigToWorld %s" % (path, m))
    # worldToCamera takes the probe's own position to the origin.
    w2c = s.getattribute("worldToCamera")
    p = (0.5 + z, 1.0, -2.0)
    q = [sum(p[i] * w2c[4 * i + j] for i in range(3)) + w2c[12 + j] for j in range(3)]
    if max(abs(v) for v in q) > 1e-5:
        fail("%s: worldToCamera does not take the position to the origin: %s" % (path, q))
    print("%s: attributes of frame %d as written" % (path, frame))


if __name__ == "__main__":
    what = sys.argv[1]
    if what == "env":
        env(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]))
    elif what == "pixels":
        pixels(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]))
    elif what == "attrs":
        attrs(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
    elif what == "disc":
        disc(sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6]))
    else:
        fail("unknown check " + what)
