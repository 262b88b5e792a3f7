#!/bin/sh
# lighting-volume.sh — `pseq export vdb --lighting` through the add-on's
# Volume import, rendered by Cycles from above (orthographic, one pixel per
# voxel column, emission only): each pixel must be the grid's own integral
# of `color` along its column, read with pyopenvdb (check_volume.py), so the
# volume lies along the path in Blender's z-up world; a volume left standing
# on end (the file's y taken as up) must be far off.
# Then with --density D: the file's `density` grid read back with pyopenvdb
# (a fog-volume float grid, D in exactly the voxels `color` has), and the
# add-on's material using it: made absorbing only in front of a white
# world, each pixel is the transmittance exp(−D · voxel · n) of a column
# of n active voxels (Beer–Lambert; linear interpolation between voxel
# centres integrates a column to exactly D · voxel · n).
set -u
. "$top_srcdir/tests/blender/common.sh"
cd "$tmp" || exit 1
"$top_builddir/tests/render/make-volume" v.pseq 24 64x32 half > /dev/null || { echo "FAIL: make-volume"; exit 1; }
"$PSEQ" export vdb --lighting v.pseq -o light.vdb --voxel 0.05 --radius 0.15 || { echo "FAIL: export vdb"; exit 1; }
# 7 x 23 voxel columns (x from -0.15, z from -0.55, 0.05 m) seen from +y
cat > top.json <<'JSON'
{ "probeseq_render": 1,
  "camera": { "type": "orthographic", "position": [0, 1, 0], "look_at": [0, 0, 0], "up": [0, 0, -1],
              "height_m": 1.15, "width": 7, "height": 23 },
  "light": { "file": "v.pseq" }, "materials": {} }
JSON
"$py" -c 'import pyopenvdb, sys
g = pyopenvdb.read(sys.argv[1], "color"); print(g.evalActiveVoxelBoundingBox(), g.transform.indexToWorld((0, 0, 0)))' \
  light.vdb
blender_render top top.json --samples 4 --point-pixels --volume light.vdb || fail "blender"
set -- $("$py" "$here/check_volume.py" top.0000.exr light.vdb) || fail "check_volume.py"
echo "Cycles vs the grid's column integrals: relative RMSE $1 (standing on end: $2), mean ratio $3"
below "$1" 0.2 || fail "relative RMSE $1 is not below 0.2"
below "$(awk -v a="$1" 'BEGIN { print 3 * a }')" "$2" || fail "on end ($2) is not 3x worse than $1"

"$PSEQ" export vdb --lighting v.pseq -o dense.vdb --voxel 0.05 --radius 0.15 --density 2 > /dev/null ||
  { echo "FAIL: export vdb --density"; exit 1; }
"$py" - dense.vdb <<'PY' || fail "the density grid is not D in the active voxels of color"
import sys
import numpy as np, pyopenvdb as vdb
grids, _ = vdb.readAll(sys.argv[1])
g = {x.name: x for x in grids}
d, c = g["density"], g["color"]
on = lambda x: sorted(tuple(v.min) for v in x.citerOnValues())
values = np.array([v.value for v in d.citerOnValues()])
print(f"density: {type(d).__name__}, class {d.gridClass}, {d.activeVoxelCount()} voxels (color {c.activeVoxelCount()}),"
      f" values {values.min()}..{values.max()}")
ok = (isinstance(d, vdb.FloatGrid) and d.gridClass == vdb.GridClass.FOG_VOLUME and on(d) == on(c)
      and np.all(values == 2.0) and list(d.transform.indexToWorld((1, 2, 3))) == list(c.transform.indexToWorld((1, 2, 3))))
sys.exit(0 if ok else 1)
PY
blender_render absorb top.json --samples 4 --point-pixels --volume dense.vdb --absorb || fail "blender (density)"
"$py" - absorb.0000.exr dense.vdb <<'PY' || fail "the add-on's material does not absorb as the density grid says"
import sys
import numpy as np, OpenImageIO as oiio, pyopenvdb as vdb
px = np.asarray(oiio.ImageInput.open(sys.argv[1]).read_image("float"), dtype=float)[..., :3].mean(axis=2)
g = vdb.read(sys.argv[2], "density")
(i0, j0, k0), (i1, j1, k1) = g.evalActiveVoxelBoundingBox()
dense = np.zeros((i1 - i0 + 1, j1 - j0 + 1, k1 - k0 + 1))
g.copyToArray(dense, ijk=(i0, j0, k0))
want = np.exp(-dense.sum(axis=1).T * g.transform.voxelSize()[0])  # [k][i], as check_volume.py
# relative RMSE of the absorbed share 1 − T (a material ignoring the grid: 1)
err = np.sqrt(np.sum((px - want) ** 2) / np.sum((1 - want) ** 2)) if px.shape == want.shape else 1
print(f"transmittance: Cycles {px.min():.4f}..{px.max():.4f}, Beer-Lambert {want.min():.4f}..{want.max():.4f};"
      f" absorbed share 1 - T: relative RMSE {err:.4f}, mean ratio {(1 - px).mean() / (1 - want).mean():.4f}")
sys.exit(0 if err < 0.15 else 1)
PY
[ "$fails" = 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "lighting-volume: ok"
