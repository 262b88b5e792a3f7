"""compare.py TEST.exr REFERENCE.exr — relative RMSE of TEST against
REFERENCE over the pixels where REFERENCE's alpha (the share of camera
samples that met an object) is above 0.99: sqrt(Σ(t − r)²) / sqrt(Σ r²)
over their RGB. Also the ratio of the mean radiances. Read with
OpenImageIO (Debian's python3-openimageio), not with probeseq."""
import sys

import numpy as np
import OpenImageIO as oiio


def read(path):
    image = oiio.ImageInput.open(path)
    if image is None:
        sys.exit(f"compare.py: {path}: {oiio.geterror()}")
    pixels = image.read_image("float")
    image.close()
    return np.asarray(pixels, dtype=np.float64)


test, ref = read(sys.argv[1]), read(sys.argv[2])
if test.shape[:2] != ref.shape[:2]:
    sys.exit(f"compare.py: sizes differ: {test.shape} and {ref.shape}")
mask = ref[..., 3] > 0.99
t, r = test[mask][:, :3], ref[mask][:, :3]
rmse = np.sqrt(np.sum((t - r) ** 2) / np.sum(r ** 2))
print(f"{rmse:.4f} {t.mean() / r.mean():.4f} {int(mask.sum())}")
