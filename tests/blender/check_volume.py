"""check_volume.py RENDER.exr LIGHTING.vdb — the add-on's lighting volume as
Cycles rendered it, seen from above (an orthographic camera looking down
Blender's -Z, probeseq's -y, one pixel per voxel column, pixel centres
only), against the grid itself read with pyopenvdb: an emission-only
volume shows the integral of `color` along each ray, Σ_j color(i, j, k)·voxel
for the column (i, k) (trilinear interpolation between voxel centres,
falling to zero half a voxel outside, integrates to exactly that). Image
column c is x index i = c, row r (from the top, Blender +Y = probeseq -z at
the top) is z index k = r. Prints the relative RMSE and the same for the
volume left standing on end (summed along z instead), which must be far
worse. Debian's python3-openvdb and python3-openimageio, not probeseq."""
import sys

import numpy as np
import OpenImageIO as oiio
import pyopenvdb as vdb

image = oiio.ImageInput.open(sys.argv[1])
if image is None:
    sys.exit(f"check_volume.py: {sys.argv[1]}: {oiio.geterror()}")
pixels = np.asarray(image.read_image("float"), dtype=np.float64)[..., :3]
image.close()
grid = vdb.read(sys.argv[2], "color")
(i0, j0, k0), (i1, j1, k1) = grid.evalActiveVoxelBoundingBox()
voxel = grid.transform.voxelSize()[0]
dense = np.zeros((i1 - i0 + 1, j1 - j0 + 1, k1 - k0 + 1, 3))
grid.copyToArray(dense, ijk=(i0, j0, k0))
expected = dense.sum(axis=1).transpose(1, 0, 2) * voxel  # [k][i][rgb]
if pixels.shape != expected.shape:
    sys.exit(f"check_volume.py: render is {pixels.shape[1]}x{pixels.shape[0]}, the grid's columns "
             f"{expected.shape[1]}x{expected.shape[0]}")
rmse = np.sqrt(np.sum((pixels - expected) ** 2) / np.sum(expected ** 2))
# standing on end: the file's own y up taken as Blender's up, columns along z
on_end = dense.sum(axis=2)[:, ::-1, :].transpose(1, 0, 2) * voxel
shape = (min(on_end.shape[0], pixels.shape[0]), min(on_end.shape[1], pixels.shape[1]))
wrong = np.sqrt(np.sum((pixels[:shape[0], :shape[1]] - on_end[:shape[0], :shape[1]]) ** 2)
                / np.sum(on_end[:shape[0], :shape[1]] ** 2))
print(f"{rmse:.4f} {wrong:.4f} {pixels.mean() / expected.mean():.4f}")
