# check_vdb.py — checks of `pseq export vdb` output with Debian's pyopenvdb
# (/usr/bin/python3) against the closed form of the test fixture
# (fixture.py): volume slices hold it in world directions.
#
#   check_vdb.py probe FILE W H SLICES Z0 DZ TOL
#   check_vdb.py lighting FILE VOXEL RADIUS TOL   (the constant-z fixture)
#   check_vdb.py lighting-axis FILE TOL           (the fixture linear in z)
import math
import os
import random
import sys

import pyopenvdb as vdb

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fixture import latlong_direction, radiance  # noqa: E402


def fail(msg):
    print("check_vdb: " + msg, file=sys.stderr)
    sys.exit(1)


def close(a, b, tol):
    return all(abs(x - y) <= tol for x, y in zip(a, b))


def probe(path, w, h, slices, z0, dz, tol):
    grids, meta = vdb.readAll(path)
    if [g.name for g in grids] != ["radiance"]:
        fail("%s: grids %s, want ['radiance']" % (path, [g.name for g in grids]))
    g = grids[0]
    if type(g).__name__ != "Vec3SGrid" or g.gridClass != "unknown" or g.vectorType != "invariant":
        fail("%s: %s class %s vector_type %s" % (path, type(g).__name__, g.gridClass, g.vectorType))
    if meta.get("pseq:mapping") != "latlong" or "pseq:index_space" not in meta:
        fail("%s: file metadata %s" % (path, sorted(meta)))
    if g.evalActiveVoxelBoundingBox() != ((0, 0, 0), (w - 1, h - 1, slices - 1)):
        fail("%s: active box %s" % (path, g.evalActiveVoxelBoundingBox()))
    if g.activeVoxelCount() != w * h * slices:
        fail("%s: %d active voxels" % (path, g.activeVoxelCount()))
    # the transform: x, y to u, v' in [0, 1], z to metres along the axis
    for ijk in [(0, 0, 0), (w - 1, h - 1, slices - 1), (3, 5, slices // 2)]:
        want = ((ijk[0] + 0.5) / w, (ijk[1] + 0.5) / h, z0 + ijk[2] * dz)
        if not close(g.transform.indexToWorld(ijk), want, 1e-9):
            fail("%s: voxel %s at %s, want %s" % (path, ijk, g.transform.indexToWorld(ijk), want))
    acc = g.getConstAccessor()
    rnd = random.Random(3)
    worst = 0
    for n in range(400):
        i, j, k = rnd.randrange(w), rnd.randrange(h), rnd.randrange(slices)
        # y counts rows from the bottom: image row h-1-j
        want = radiance(latlong_direction(i, h - 1 - j, w, h), z0 + k * dz)
        got = acc.getValue((i, j, k))
        worst = max(worst, max(abs(a - b) / b for a, b in zip(got, want)))
    if worst > tol:
        fail("%s: values off by %g (> %g)" % (path, worst, tol))
    print("%s: radiance grid %dx%dx%d, transform and 400 voxels within %.2g" % (path, w, h, slices, worst))


def closed_form(scale):
    """color and sh_0..sh_8 of L(d) = scale (a_c + b_c d_c) (fixture.py's
    radiance at one position, scale = 1 + z/2)."""
    factor = (1.0, 0.5, 2.0)
    a = [1.25 * f * scale for f in factor]
    want = {"color": [math.pi * x for x in a], "sh_0": [2 * math.sqrt(math.pi) * x for x in a]}
    c1 = math.sqrt(4 * math.pi / 3) * scale
    for i in range(1, 9):
        want["sh_%d" % i] = [0.0, 0.0, 0.0]
    want["sh_3"][0], want["sh_1"][1], want["sh_2"][2] = c1 * factor[0], c1 * factor[1], c1 * factor[2]
    return want


def lighting_axis(path, tol):
    """The fixture whose light grows along the path (linear in z): at voxels
    on the capture axis (origin (0.5, 1, -2), direction +x) every ray's
    projection (Eq. 5) is the voxel's own z = x - 0.5, so the light there is
    the closed form scaled by 1 + z/2, up to the single-viewpoint offset of
    a few centimetres (the caller's tolerance). Voxels within 0.1 m of the
    path's ends (clamping) are left out."""
    grids, meta = vdb.readAll(path)
    accs = {g.name: g.getConstAccessor() for g in grids}
    worst, n, zs = 0, 0, []
    for item in grids[0].citerOnValues():
        p = grids[0].transform.indexToWorld(item.min)
        z = p[0] - 0.5
        if abs(p[1] - 1) > 1e-6 or abs(p[2] + 2) > 1e-6 or not 0.1 <= z <= 0.4:
            continue
        want = closed_form(1 + 0.5 * z)
        scale = max(abs(x) for x in want["sh_0"])
        for name, w in want.items():
            got = accs[name].getValue(item.min)
            worst = max(worst, max(abs(g - v) for g, v in zip(got, w)) / scale)
        n += 1
        zs.append(z)
    if n < 3:
        fail("%s: only %d voxels on the axis" % (path, n))
    if worst > tol:
        fail("%s: on the axis, coefficients off by %.5f of L_00 (> %g)" % (path, worst, tol))
    print("%s: %d voxels on the axis (z %.3f..%.3f m): color and sh_0..sh_8 within %.2g of the closed form"
          % (path, n, min(zs), max(zs), worst))


def lighting(path, voxel, radius, tol):
    """The constant-z fixture: every voxel sees the same light L(d) = a_c + b_c d_c
    (channel c grows along world axis c), whose order-2 SH coefficients are
    L_00 = a_c 2 sqrt(pi), b_c sqrt(4 pi / 3) on the channel's own axis and 0
    elsewhere; the irradiance averaged over orientations is pi a_c."""
    grids, meta = vdb.readAll(path)
    names = [g.name for g in grids]
    want_names = ["color"] + ["sh_%d" % i for i in range(9)]
    if names != want_names:
        fail("%s: grids %s, want %s" % (path, names, want_names))
    if "pseq:sh_basis" not in meta or meta.get("pseq:lookup", "").find("reprojected") < 0:
        fail("%s: file metadata %s" % (path, sorted(meta)))
    for g in grids:
        if type(g).__name__ != "Vec3SGrid" or g.gridClass != "unknown" or g.vectorType != "invariant":
            fail("%s: grid %s: %s class %s vector_type %s" % (path, g.name, type(g).__name__, g.gridClass,
                                                               g.vectorType))
        if not close(g.transform.voxelSize(), (voxel, voxel, voxel), 1e-12):
            fail("%s: grid %s voxel size %s" % (path, g.name, g.transform.voxelSize()))
    for i, g in enumerate(grids[1:]):
        lm = {0: (0, 0), 1: (1, -1), 2: (1, 0), 3: (1, 1), 4: (2, -2), 5: (2, -1), 6: (2, 0), 7: (2, 1), 8: (2, 2)}[i]
        if (g.metadata["pseq:sh_l"], g.metadata["pseq:sh_m"]) != lm:
            fail("%s: %s is (l, m) = (%s, %s), want %s" % (path, g.name, g.metadata["pseq:sh_l"],
                                                          g.metadata["pseq:sh_m"], lm))
    want = closed_form(1.0)
    # the path: the fixture's 11 probes along +x from (0.5, 1, -2), 0.05 m apart
    first, last = (0.5, 1.0, -2.0), (1.0, 1.0, -2.0)
    worst, n = 0, 0
    accs = {g.name: g.getConstAccessor() for g in grids}
    for item in grids[0].citerOnValues():
        lo, hi = item.min, item.max
        if lo != hi:
            fail("%s: active tiles" % path)
        p = grids[0].transform.indexToWorld(lo)
        t = min(max((p[0] - first[0]) / (last[0] - first[0]), 0), 1)
        q = (first[0] + t * (last[0] - first[0]), first[1], first[2])
        dist = math.sqrt(sum((x - y) ** 2 for x, y in zip(p, q)))
        if dist > radius + 1e-9:
            fail("%s: voxel %s at %s lies %.4f m from the path, more than %g" % (path, lo, p, dist, radius))
        for name, w in want.items():
            got = accs[name].getValue(lo)
            scale = max(abs(x) for x in want["sh_0"])
            worst = max(worst, max(abs(g - v) for g, v in zip(got, w)) / scale)
        n += 1
    if n == 0:
        fail("%s: no active voxels" % path)
    if worst > tol:
        fail("%s: coefficients off by %.5f of L_00 (> %g)" % (path, worst, tol))
    print("%s: %d voxels within %g m of the path; color and sh_0..sh_8 within %.2g of the closed form"
          % (path, n, radius, worst))


if __name__ == "__main__":
    what = sys.argv[1]
    if what == "probe":
        probe(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6]),
              float(sys.argv[7]), float(sys.argv[8]))
    elif what == "lighting-axis":
        lighting_axis(sys.argv[2], float(sys.argv[3]))
    elif what == "lighting":
        lighting(sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]))
    else:
        fail("unknown check " + what)
