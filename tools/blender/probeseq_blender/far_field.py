"""far_field.py — the far field's irradiance at points of static diffuse
surfaces, from environment1D (numpy only, no bpy, so it runs and is tested
outside Blender too; bake.py is its Blender side).

For a point P with unit normal n the far field lights a Lambertian surface
with irradiance

    E(P, n) = ∫_{Ω(n)} L_far(P, ω) V(P, ω) (n·ω) dω

where L_far is environment1D's radiance at P (the reprojected lookup, the
paper's Eq. 5) with the compact sources taken out — they are Blender point
lights already (lights.py) — and V is 1 where the scene leaves the direction
open. It is estimated with M directions cosine-distributed over the
hemisphere (Malley's method on a stratified grid: p(ω) = (n·ω)/π), so
E ≈ (π / M) Σ L_far V.

Taking a source out: environment1D shows a source at X to P in direction
X − V, V the axis point whose view of X the lookup returns
(pseq_env1d_apparent_viewpoint, spec/environment1d.md §7), not X − P. A
direction inside that cone (angular radius asin(r/|X − V|) plus `margin`
radians, for the lookup's interpolation across texels; `pseq export lights`
uses two texels the same way, render/light_export.c) is left out of the sum and the estimate is
renormalised over the directions kept, i.e. the source's patch of sky gets
the mean of the rest of the far field. The cone is a few degrees wide, so
that is a small bias; leaving the lookup's source pixels in would count the
source twice (point light + baked) and, sampled this sparsely, as noise.
Directions a source would have filled that are blocked (V = 0) stay in the
sum with 0: the far field behind an occluder is dark as it should be."""
import math

import numpy as np


def cosine_directions(m):
    """About m directions over the local hemisphere z > 0, cosine-
    distributed (stratified k × k grid of (u1, u2), cell centres, Malley's
    method: r = √u1, φ = 2π u2); an (k², 3) array."""
    k = max(1, int(round(math.sqrt(m))))
    u1, u2 = np.meshgrid((np.arange(k) + 0.5) / k, (np.arange(k) + 0.5) / k, indexing="ij")
    r, phi = np.sqrt(u1.ravel()), 2 * np.pi * u2.ravel()
    z = np.sqrt(np.maximum(0.0, 1 - r * r))
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def frames(normals):
    """An orthonormal tangent, bitangent per unit normal (N×3 each),
    Duff et al. 2017 ("Building an orthonormal basis, revisited")."""
    n = np.asarray(normals, dtype=np.float64)
    s = np.where(n[:, 2] >= 0, 1.0, -1.0)
    a = -1.0 / (s + n[:, 2])
    b = n[:, 0] * n[:, 1] * a
    t = np.stack([1 + s * n[:, 0] ** 2 * a, s * b, -s * n[:, 0]], axis=1)
    bt = np.stack([b, s + n[:, 1] ** 2 * a, -n[:, 1]], axis=1)
    return t, bt


def hemisphere(normals, local):
    """World directions (N, M, 3): the local directions turned onto each normal."""
    n = np.asarray(normals, dtype=np.float64)
    t, bt = frames(n)
    return (local[None, :, 0:1] * t[:, None, :] + local[None, :, 1:2] * bt[:, None, :]
            + local[None, :, 2:3] * n[:, None, :])


def source_mask(points, dirs, sources, margin, viewpoint=None):
    """(N, M) booleans: direction dirs[i, j] from points[i] falls inside a
    source's cone (see the module's comment). sources: dicts with
    "position" and "radius_m", in the points' frame; viewpoint(P, X) → the
    apparent viewpoints (N×3), or None for P itself."""
    masked = np.zeros(dirs.shape[:2], dtype=bool)
    for s in sources:
        X = np.asarray(s["position"], dtype=np.float64)
        v = X[None, :] - (viewpoint(points, X) if viewpoint is not None else points)
        dist = np.linalg.norm(v, axis=1)
        half = np.arcsin(np.clip(s.get("radius_m", 0.0) / np.maximum(dist, 1e-12), 0.0, 1.0)) + margin
        cos_limit = np.cos(np.minimum(np.pi, half))
        cosines = np.einsum("nmk,nk->nm", dirs, v / np.maximum(dist, 1e-12)[:, None])
        masked |= cosines >= cos_limit[:, None]
    return masked


def irradiance(points, normals, lookup, visible=None, sources=(), margin=0.0, directions=256, chunk=4096,
               viewpoint=None):
    """E (N×3, float64) at points (N×3) with unit normals (N×3), all in the
    lookup's frame. lookup(P, d) → radiance (K×3) for K points and
    directions (probeseq's Env1D); visible(P, d) → K booleans, or None for an
    open scene; sources, margin and viewpoint as in source_mask. Returns E and the
    share of directions left out for the sources."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    normals = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    local = cosine_directions(directions)
    m = len(local)
    out = np.zeros((len(points), 3))
    left_out = 0
    for begin in range(0, len(points), chunk):
        P, n = points[begin:begin + chunk], normals[begin:begin + chunk]
        d = hemisphere(n, local)
        keep = ~source_mask(P, d, sources, margin, viewpoint)
        left_out += int((~keep).sum())
        flat_p = np.repeat(P, m, axis=0)
        flat_d = d.reshape(-1, 3)
        L = np.asarray(lookup(flat_p, flat_d), dtype=np.float64).reshape(len(P), m, 3)
        if visible is not None:
            V = np.asarray(visible(flat_p, flat_d), dtype=np.float64).reshape(len(P), m)
        else:
            V = np.ones((len(P), m))
        kept = keep.sum(axis=1)
        total = np.einsum("nm,nmc->nc", V * keep, L)
        out[begin:begin + chunk] = np.pi * total / np.maximum(kept, 1)[:, None]
    return out, left_out / max(1, len(points) * m)


def cone_directions(axes, lo, hi, rings, spokes):
    """Directions uniform in solid angle between polar angles lo and hi (N
    each, radians) about unit axes (N×3): a stratified grid of `rings` in
    cos θ by `spokes` in φ, cell centres; (N, rings·spokes, 3) and each
    band's solid angle 2π(cos lo − cos hi) (N)."""
    u1, u2 = np.meshgrid((np.arange(rings) + 0.5) / rings, (np.arange(spokes) + 0.5) / spokes, indexing="ij")
    c_lo, c_hi = np.cos(np.asarray(lo, dtype=np.float64)), np.cos(np.asarray(hi, dtype=np.float64))
    c = c_lo[:, None] - u1.ravel()[None, :] * (c_lo - c_hi)[:, None]
    r, phi = np.sqrt(np.maximum(0.0, 1 - c * c)), 2 * np.pi * u2.ravel()[None, :]
    axes = np.asarray(axes, dtype=np.float64)
    t, bt = frames(axes)
    d = ((r * np.cos(phi))[..., None] * t[:, None, :] + (r * np.sin(phi))[..., None] * bt[:, None, :]
         + c[..., None] * axes[:, None, :])
    return d, 2 * np.pi * (c_lo - c_hi)


def source_tint(points, normals, lookup, sources, margin, viewpoint=None, directions=256, chunk=4096):
    """Per point the ratio (N×3) of the light environment1D shows from the
    compact sources to what Blender's point lights give (lights.py), both
    without occlusion:

        k(P) = Σ_s ∫_cone_s (L(P, ω) − B_s) (n·ω)⁺ dω  /  Σ_s I_s (n·u_s)⁺ / |X_s − P|²

    the cone as in source_mask, u_s the unit X_s − P, and B_s the far field
    just around the source: the mean of the lookup over a ring one `margin`
    wide outside the cone (the local background, as `pseq export lights`
    measures I against the far field at the source's own texels; the
    hemisphere's mean would add or take away the difference between the
    sky there and everywhere else, times the cone). Cycles' point light
    gives the denominator, with its own exact shadows; a material whose
    BSDF colour is scaled by k then shows the numerator, the lookup's view
    of the source as it varies along the path (a projector that is
    brighter seen from one end, the reprojection's own rendition of a near
    source). Where no light reaches P (denominator 0), k = 1."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    normals = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    if len(points) > chunk:  # bounded memory: chunk × directions lookups at a time
        return np.concatenate([source_tint(points[b:b + chunk], normals[b:b + chunk], lookup, sources, margin,
                                           viewpoint, directions, chunk)
                               for b in range(0, len(points), chunk)])
    shown, lamp = np.zeros_like(points), np.zeros_like(points)
    for s in sources:
        X = np.asarray(s["position"], dtype=np.float64)
        V = viewpoint(points, X) if viewpoint is not None else points
        v = X[None, :] - V
        dist = np.maximum(np.linalg.norm(v, axis=1), 1e-12)
        axis = v / dist[:, None]
        half = np.minimum(np.pi, np.arcsin(np.minimum(1.0, s.get("radius_m", 0.0) / dist)) + margin)
        # the source's image is peaked: many rings inside the cone; the
        # background is smooth: a few in the ring around it
        rings = max(4, int(round(directions / 16)))
        d, omega = cone_directions(axis, np.zeros(len(points)), half, rings, 16)
        ring_d, _ = cone_directions(axis, half, np.minimum(np.pi, half + margin), 2, 16)
        both = np.concatenate([d, ring_d], axis=1)
        L = np.asarray(lookup(np.repeat(points, both.shape[1], axis=0), both.reshape(-1, 3)), dtype=np.float64)
        L = L.reshape(len(points), both.shape[1], 3)
        k = d.shape[1]
        background = L[:, k:].mean(axis=1)
        cos = np.maximum(0.0, np.einsum("nkc,nc->nk", d, normals))
        shown += (omega / k)[:, None] * np.einsum("nkc,nk->nc", L[:, :k] - background[:, None, :], cos)
        u = X[None, :] - points
        d2 = np.maximum(np.einsum("nk,nk->n", u, u), 1e-24)
        cos = np.maximum(0.0, np.einsum("nk,nk->n", u, normals) / np.sqrt(d2))
        lamp += (cos / d2)[:, None] * np.maximum(0.0, np.asarray(s["intensity"], dtype=np.float64))[None, :]
    tint = np.ones_like(points)
    lit = lamp > 1e-6 * max(1e-30, lamp.max())
    tint[lit] = np.maximum(0.0, shown[lit]) / lamp[lit]
    return tint
