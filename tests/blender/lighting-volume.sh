#!/bin/sh
# lighting-volume.sh — `pseq export vdb --lighting` through the add-on's
# Volume import, rendered by Cycles from above (orthographic, one pixel per
# voxel column, emission only): each pixel must be the grid's own integral
# of `color` along its column, read with pyopenvdb (check_volume.py), so the
# volume lies along the path in Blender's z-up world; a volume left standing
# on end (the file's y taken as up) must be far off.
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
[ "$fails" = 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "lighting-volume: ok"
