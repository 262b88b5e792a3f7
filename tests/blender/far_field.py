"""far_field.py (tests) — the bake's numerics (tools/blender/probeseq_blender/
far_field.py) against closed forms, with /usr/bin/python3 and numpy, no
Blender:
  1. a uniform sky L: E = π L on any normal;
  2. a sky L(ω) = max(0, a·ω) (a unit): E(n = a) = ∫ cos² dω = 2π/3;
  3. an occluder that closes every direction with ω_z < 0.5 for n = +z:
     E = π L · sin²60° = π L · 3/4 (the open cap's cosine-weighted share);
  4. a compact source of radius r at distance D, radiance Ls over the far
     field L: the mask leaves out about its cone, E stays π L, and the tint
     is ∫cone (Ls − L) cos dω / (I cos θ / D²) with I = (Ls − L) π r², 1 to
     the cone's discretisation (small source: within 5 %), also on a far
     field that is brighter around the source than on average."""
import importlib.util
import math
import os
import sys

import numpy as np

# the add-on's bpy-free module by its path (the package's __init__ needs bpy)
spec = importlib.util.spec_from_file_location("far_field", os.path.join(sys.argv[1], "far_field.py"))
ff = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ff)

fails = 0


def check(what, got, want, tol):
    global fails
    ok = np.all(np.abs(np.asarray(got) / want - 1) < tol)
    got = np.round(np.asarray(got, dtype=float).ravel()[:3], 5)
    print(f"{what}: {got} closed form {want:.5f} {'ok' if ok else 'FAIL'}")
    fails += not ok


rng = np.random.default_rng(1)
n = rng.normal(size=(50, 3))
n /= np.linalg.norm(n, axis=1)[:, None]
P = rng.uniform(-1, 1, size=(50, 3))
E, _ = ff.irradiance(P, n, lambda p, d: np.full((len(p), 3), 2.0))
check("1. uniform sky", E, 2 * math.pi, 1e-9)

a = np.array([0.0, 0.6, 0.8])
E, _ = ff.irradiance(np.zeros(3), a, lambda p, d: np.maximum(0, d @ a)[:, None] * np.ones(3), directions=4096)
check("2. cosine sky on its axis", E, 2 * math.pi / 3, 0.01)

E, _ = ff.irradiance(np.zeros(3), [0, 0, 1.0], lambda p, d: np.ones((len(p), 3)),
                     visible=lambda p, d: d[:, 2] >= 0.5, directions=4096)
check("3. occluded below 30 degrees elevation", E, math.pi * 0.75, 0.01)

L, Ls, r, D = 1.0, 5000.0, 0.01, 1.0
X = np.array([0.3, 0.0, math.sqrt(D * D - 0.09)])
u = X / D


def sky(p, d):
    d = d / np.linalg.norm(d, axis=1)[:, None]
    inside = (d @ u) >= math.cos(math.asin(r / D))
    return np.where(inside, Ls, L)[:, None] * np.ones(3)


source = {"position": X.tolist(), "radius_m": r, "intensity": [(Ls - L) * math.pi * r * r] * 3}
E, share = ff.irradiance(np.zeros(3), [0, 0, 1.0], sky, sources=[source], margin=0.01, directions=4096)
check("4a. far field with the source left out", E, math.pi * L, 0.01)
print(f"    directions left out: {100 * share:.3f} %")
k = ff.source_tint(np.zeros((1, 3)), [[0, 0, 1.0]], sky, [source], 0.01, directions=4096)
check("4b. tint of a source the lookup shows as the point light gives", k, 1.0, 0.05)
k2 = ff.source_tint(np.zeros((1, 3)), [[0, 0, 1.0]], lambda p, d: 2 * sky(p, d) - L, [source], 0.01,
                    directions=4096)
check("4c. a source the lookup shows twice as bright", k2, 2.0, 0.05)


def graded(p, d):  # the source on a far field that is 1 + 3·max(0, ω_x): brighter around it than on average
    d = d / np.linalg.norm(d, axis=1)[:, None]
    base = 1 + 3 * np.maximum(0.0, d[:, 0])
    inside = (d @ u) >= math.cos(math.asin(r / D))
    return np.where(inside, base + (Ls - L), base)[:, None] * np.ones(3)


k3 = ff.source_tint(np.zeros((1, 3)), [[0, 0, 1.0]], graded, [source], 0.01, directions=4096)
check("4d. the same source on a graded far field (the background taken around it)", k3, 1.0, 0.05)
sys.exit(1 if fails else 0)
