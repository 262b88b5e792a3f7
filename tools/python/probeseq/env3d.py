"""environment3D (spec/environment3d.md; render/pseq_env3d.h) over a probe
set, vectorised as environment1D is (env.py): N×3 points and directions in,
N×3 radiance out, in one call into pseq_environment3d_batch (the module
pseq-python; ctypes releases the GIL)."""
import ctypes as C
import os

import numpy as np

from . import _structs as S
from ._lib import Closing, check, render, text
from .env import ENV_ALLOW_DECODE, batch
from .volume import ProbeSet


class Env3D(Closing):
    """The light-field lookup over one probe set: for a ray (P, d) the probes
    nearest the point where its line crosses the capture plane, one in each
    quadrant about it, blended bilinearly (k=1: the nearest alone;
    angular_weight_m is not used), focused at
    focus_m (0: parallel rays) or at a compact source (`sources`: rows of x,
    y, z, radius in metres, scene frame; None: found from the set when
    find_sources). A set on one line (within line_tolerance_m; 0: automatic,
    < 0: never) falls back to environment1D's reprojected mode
    (single_path). Placement and intensity as Env1D's. Call it with P and d
    (N×3, or 3 for one; broadcast): radiance (N×3 float32)."""

    def __init__(self, probe_set, *, k=2, angular_weight_m=0.05, focus_m=0.0, line_tolerance_m=0.0, sources=None,
                 focus_capture=2.0, find_sources=True, translate=(0, 0, 0), rotate=(1, 0, 0, 0), scale=1.0,
                 intensity=1.0):
        if isinstance(probe_set, ProbeSet):
            path, which = probe_set.path, probe_set.ordinal
        else:
            path, which = os.fspath(probe_set), 0
        self.path = path
        self._env = C.c_void_p()
        config = S.Env3DConfig()
        config.size, config.k = C.sizeof(S.Env3DConfig), int(k)
        config.angular_weight_m, config.focus_m = float(angular_weight_m), float(focus_m)
        config.line_tolerance_m = float(line_tolerance_m)
        config.placement = S.Placement(S.c_double3(*translate), S.c_double4(*rotate), float(scale))
        config.intensity, config.focus_capture = float(intensity), float(focus_capture)
        config.find_sources = int(bool(find_sources))
        if sources is not None:
            rows = np.asarray(sources, np.float64).reshape(-1, 4)
            self._sources = (S.Env3DSource * max(len(rows), 1))()  # pseq_env3d_open copies them
            for i, (x, y, z, r) in enumerate(rows):
                self._sources[i] = S.Env3DSource(S.c_double3(x, y, z), r)
            config.sources, config.source_count = self._sources, len(rows)
        rc = render.pseq_env3d_open(C.byref(self._env), os.fsencode(path), which, ENV_ALLOW_DECODE,
                                    C.byref(config))
        if rc:
            message = text(render.pseq_env3d_message(self._env))
            self.close()
            check(rc, message, path)
        self.single_path = bool(render.pseq_env3d_is_single_path(self._env))

    def __call__(self, P, d):
        return self.lookup(P, d)

    def lookup(self, P, d):
        """Radiance (N×3 float32; 3 for a single point and direction)."""
        return batch(render.pseq_environment3d_batch, self._env, P, d, self.path)

    def close(self):
        if getattr(self, "_env", None):
            render.pseq_env3d_close(C.byref(self._env))


def env3d(probe_set, **options):
    """An Env3D over `probe_set` (a ProbeSet of an open File, or a path: its
    first probe set); options as Env3D's."""
    return Env3D(probe_set, **options)


__all__ = ["Env3D", "env3d"]
