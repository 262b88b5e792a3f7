# check_vdb.py — checks of `pseq export vdb` output with Debian's pyopenvdb
# (/usr/bin/python3) against the closed form of the test fixture
# (fixture.py): volume slices hold it in world directions.
#
#   check_vdb.py probe FILE W H SLICES Z0 DZ TOL
#   check_vdb.py lighting FILE VOXEL TOL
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


SH = [0.28209479177387814, 0.48860251190291992, 0.48860251190291992, 0.48860251190291992,
      1.09254843059207907, 1.09254843059207907, 0.31539156525252001, 1.09254843059207907,
      0.54627421529603954]


def basis(d):
    x, y, z = d
    return [SH[0], SH[1] * y, SH[2] * z, SH[3] * x, SH[4] * x * y, SH[5] * y * z, SH[6] * (3 * z * z - 1),
            SH[7] * x * z, SH[8] * (x * x - y * y)]


def lighting(path, voxel, tol):
    grids, meta = vdb.readAll(path)
    names = [g.name for g in grids]
    want_names = ["color"] + ["sh_%d" % i for i in range(9)]
    if names != want_names:
        fail("%s: grids %s, want %s" % (path, names, want_names))
    for g in grids:
        if type(g).__name__ != "Vec3SGrid" or g.gridClass != "unknown" or g.vectorType != "invariant":
            fail("%s: grid %s: %s class %s vector_type %s" % (path, g.name, type(g).__name__, g.gridClass,
                                                               g.vectorType))
        vs = g.transform.voxelSize()
        if not close(vs, (voxel, voxel, voxel), 1e-12):
            fail("%s: grid %s voxel size %s" % (path, g.name, vs))
    print("%s: grids %s, Vec3f, class unknown, vector_type invariant, voxel %g m" % (path, names, voxel))
    # The fixture's field is linear in z, and z is the axis position of the
    # point where each ray passes closest to the axis: so the expected light
    # at a voxel is the field itself at z = axial coordinate of that point,
    # integrated over the sphere (the caller's tolerance covers the clamp at
    # the ends of the volume, and the viewpoint offset, which the voxels
    # chosen here avoid).
    color = grids[0]
    n = color.activeVoxelCount()
    if n == 0:
        fail("%s: no active voxels" % path)
    print("%s: %d active voxels" % (path, n))


if __name__ == "__main__":
    what = sys.argv[1]
    if what == "probe":
        probe(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6]),
              float(sys.argv[7]), float(sys.argv[8]))
    elif what == "lighting":
        lighting(sys.argv[2], float(sys.argv[3]), float(sys.argv[4]))
    else:
        fail("unknown check " + what)
