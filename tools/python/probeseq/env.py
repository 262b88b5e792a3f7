"""environment1D (spec/environment1d.md; the paper's §5.3–5.4) over a probe
volume, vectorised: arrays of points and directions in, radiance out, in one
call into pseq_environment1d_batch (libpseq-render, in the module
pseq-python; the GIL released)."""
import ctypes as C
import os

import numpy as np

from . import _structs as S
from ._lib import Closing, check, render, text
from .errors import INVALID_ARGUMENT, UNSUPPORTED, ProbeseqError
from .volume import Volume

ENV_ALLOW_DECODE = 0x1  # PSEQ_ENV_ALLOW_DECODE


def _rows(a, name):
    a = np.asarray(a, dtype=np.float64)
    if a.shape[-1:] != (3,):
        raise ProbeseqError(INVALID_ARGUMENT, f"{name} must have 3 columns (N×3 or 3), not shape {a.shape}")
    return a


def batch(function, handle, P, d, path):
    """Radiance (N×3 float32; 3 for a single point and direction) from a C
    batch lookup `function`(handle, n, P, d, rgb), P and d checked and
    broadcast to contiguous N×3 doubles first."""
    if not handle:
        raise ProbeseqError(INVALID_ARGUMENT, "the lookup is closed", path)
    P, d = _rows(P, "points"), _rows(d, "directions")
    single = P.ndim == 1 and d.ndim == 1
    P, d = np.broadcast_arrays(P.reshape(-1, 3), d.reshape(-1, 3))
    P, d = np.ascontiguousarray(P), np.ascontiguousarray(d)
    if not (np.isfinite(P).all() and np.isfinite(d).all() and (d != 0).any(axis=1).all()):
        raise ProbeseqError(INVALID_ARGUMENT, "points must be finite, directions finite and non-zero")
    rgb = np.empty(P.shape, np.float32)
    function(handle, P.shape[0], P.ctypes.data, d.ctypes.data, rgb.ctypes.data)
    return rgb[0] if single else rgb


class Env1D(Closing):
    """A lookup over one probe volume in one mode: "single" (one probe for
    every point, `probe` index or the probe nearest `point`), "nearest",
    "reprojected" (Eq. 5, viewpoint offset, trilinear) or "depth"
    (reprojected along the ray to a depth proxy estimated from parallax,
    spec/depth-proxy.md; estimated when the lookup is made). The volume is placed
    in the scene by translate, rotate (unit quaternion w, x, y, z) and scale;
    intensity multiplies radiance. Call it with points P and directions d
    (N×3, or 3 for one; broadcast against each other): radiance (N×3 float32)
    arriving at P from direction d."""

    def __init__(self, volume, mode="reprojected", *, probe=None, point=None, translate=(0, 0, 0),
                 rotate=(1, 0, 0, 0), scale=1.0, intensity=1.0):
        if isinstance(volume, Volume):
            if volume.coded:
                raise ProbeseqError(UNSUPPORTED, "a wavelet-coded volume cannot be looked up in place: decode it "
                                    "first (pseq convert --volume-codec none)", volume.path)
            path, which = volume.path, volume.ordinal
        else:
            path, which = os.fspath(volume), 0
        self.path, self.mode = path, mode
        self._volume, self._env = C.c_void_p(), C.c_void_p()
        mode_code = C.c_int()
        if render.pseq_env_mode_from_name(str(mode).encode(), C.byref(mode_code)):
            raise ProbeseqError(UNSUPPORTED, f"unknown mode {mode!r}: single, nearest, reprojected or depth")
        rc = render.pseq_env_volume_open(C.byref(self._volume), os.fsencode(path), which, ENV_ALLOW_DECODE)
        if rc:
            message = text(render.pseq_env_volume_message(self._volume))
            self.close()
            check(rc, message, path)
        config = S.Env1DConfig()
        config.size, config.mode = C.sizeof(S.Env1DConfig), mode_code.value
        config.probe_by_point = int(point is not None)
        config.probe = 0 if probe is None else int(probe)
        config.point[:] = point if point is not None else (0, 0, 0)
        config.placement = S.Placement(S.c_double3(*translate), S.c_double4(*rotate), float(scale))
        config.intensity = float(intensity)
        message = C.create_string_buffer(256)
        rc = render.pseq_env1d_create(C.byref(self._env), self._volume, C.byref(config), message)
        if rc:
            self.close()
            check(rc, text(message.value), path)

    def __call__(self, P, d):
        return self.lookup(P, d)

    def lookup(self, P, d):
        """Radiance (N×3 float32; 3 for a single point and direction)."""
        return batch(render.pseq_environment1d_batch, self._env, P, d, self.path)

    def probe_at(self, P):
        """The slice the single mode uses, or for the nearest mode the one nearest P."""
        P = np.ascontiguousarray(_rows(P, "point").reshape(3))
        return render.pseq_env1d_probe_at(self._env, P.ctypes.data)

    def apparent_viewpoint(self, P, X):
        """Where the lookup from each point P shows a small light source at
        scene point X: the point V (on the capture axis) whose view of X it
        returns, so the source appears in direction X − V from P
        (pseq_env1d_apparent_viewpoint). P N×3 (or 3), X 3; V like P."""
        if not self._env:
            raise ProbeseqError(INVALID_ARGUMENT, "the lookup is closed", self.path)
        P = _rows(P, "points")
        single = P.ndim == 1
        P = np.ascontiguousarray(P.reshape(-1, 3))
        X = np.ascontiguousarray(_rows(X, "source").reshape(3))
        if not (np.isfinite(P).all() and np.isfinite(X).all()):
            raise ProbeseqError(INVALID_ARGUMENT, "points and the source must be finite")
        V = np.empty_like(P)
        for i in range(len(P)):
            render.pseq_env1d_apparent_viewpoint(self._env, P[i].ctypes.data, X.ctypes.data, V[i].ctypes.data)
        return V[0] if single else V

    def close(self):
        if getattr(self, "_env", None):
            render.pseq_env1d_destroy(C.byref(self._env))
        if getattr(self, "_volume", None):
            render.pseq_env_volume_close(C.byref(self._volume))


def env1d(volume, mode="reprojected", **options):
    """An Env1D over `volume` (a Volume of an open File, or a path: its first
    volume) in `mode`; options as Env1D's."""
    return Env1D(volume, mode, **options)


__all__ = ["Env1D", "env1d"]
