"""Writing a new container from numpy arrays through libpseq's writer
(pseq.h, pseq_records.h): the same code the tools write with, so the file
is the one `pseq import` or `pseq assemble` would write. The output appears
only when finish() succeeds (a `with` block that ends normally); on an
exception it is abandoned and nothing appears."""
import ctypes as C
import math
import os

import numpy as np

from . import _structs as S
from ._lib import Closing, check, pseq, text
from .errors import INVALID_ARGUMENT, STATE, ProbeseqError
from .records import BANDS, GAP_REASONS, NO_CAMERA, NO_FRAME, PIXEL_DTYPES, SphereView

CODEC_NONE, CODEC_ZSTD = 0, 1
WRITE_OVERWRITE = 0x1
SYNC_AT_CLOSE, SYNC_NEVER = 0, 1
_PIXEL_TYPES = {np.dtype(v): k for k, v in PIXEL_DTYPES.items()}


def _code(table, name, what):
    out = C.c_uint32()
    if table(str(name).encode(), C.byref(out)):
        raise ProbeseqError(INVALID_ARGUMENT, f"unknown {what} {name!r}")
    return out.value


def _pixels(a, ndim, what):
    a = np.asarray(a)
    if a.dtype not in _PIXEL_TYPES:
        a = a.astype(np.float32)
    if a.ndim != ndim or a.shape[-1] not in (1, 3):
        raise ProbeseqError(INVALID_ARGUMENT, f"{what} must be {'×'.join('KHW'[3 - ndim + 1:])}×3 "
                            f"(or ×1), not shape {a.shape}")
    return np.ascontiguousarray(a)


def _kv_array(items):
    keys = [(str(k).encode(), str(v).encode()) for k, v in dict(items).items()]
    return (S.KV * max(len(keys), 1))(*[S.KV(k, v) for k, v in keys]), len(keys)


class Writer(Closing):
    """A container being written at `path`. Records go in the order the
    methods are called; finish() writes the index and renames the file into
    place. compress: zstd for every record but the volume (always stored
    uncompressed, so that readers map it); overwrite: replace an existing
    file; sync: fsync before the rename (off for scratch files)."""

    def __init__(self, path, *, overwrite=False, compress=True, zstd_level=1, sync=True, provenance=True):
        self.path = os.fspath(path)
        self._w = C.c_void_p()
        self._provenance = provenance
        options = S.WriterOptions(C.sizeof(S.WriterOptions), CODEC_ZSTD if compress else CODEC_NONE,
                                  int(zstd_level), SYNC_AT_CLOSE if sync else SYNC_NEVER, 0,
                                  WRITE_OVERWRITE if overwrite else 0, 0)
        rc = pseq.pseq_writer_open(C.byref(self._w), os.fsencode(self.path), None, C.byref(options))
        self._check(rc)

    def _check(self, rc):
        if rc:
            message = text(pseq.pseq_writer_message(self._w)) if self._w else ""
            check(rc, message or None, self.path)

    def _handle(self):
        if not self._w:
            raise ProbeseqError(STATE, "the writer is finished or closed", self.path)
        return self._w

    # ---- records ----
    def session(self, items):
        """A session record from a dict (name, date, place, rig, operator, notes ...)."""
        kv, n = _kv_array(items)
        self._check(pseq.pseq_write_session(self._handle(), kv, n))

    def provenance(self, items):
        kv, n = _kv_array(items)
        self._check(pseq.pseq_write_provenance(self._handle(), kv, n))

    def camera(self, id, width, height, *, band="mono", bit_depth=8, exposure_count=1, name=""):
        c = S.Camera(int(id), BANDS.index(band), int(width), int(height), int(bit_depth), int(exposure_count),
                     str(name).encode()[:31])
        self._check(pseq.pseq_write_camera(self._handle(), C.byref(c)))

    def tracking(self, samples):
        """A tracking record from a structured array with probeseq's tracking
        fields (frame, time_us, position, orientation, quality), or a dict of
        columns (missing ones: frame none, time 0, identity, quality 1)."""
        if not (isinstance(samples, np.ndarray) and samples.dtype.names):
            columns = dict(samples)
            n = len(next(iter(columns.values())))
            a = np.zeros(n, S.TRACKING_DTYPE)
            a["frame"], a["orientation"][:, 0], a["quality"] = NO_FRAME, 1, 1
            for name, values in columns.items():
                a[name] = values
            samples = a
        a = np.ascontiguousarray(samples.astype(S.TRACKING_DTYPE, casting="same_kind"))
        self._check(pseq.pseq_write_tracking(self._handle(), a.ctypes.data, a.shape[0]))

    def probe(self, pixels, *, mapping="latlong", frame=0, time_us=0, camera=None, position=(0, 0, 0),
              orientation=(1, 0, 0, 0), axis_z=math.nan, ground_truth=False):
        """A probe from H×W×3 (or ×1) float16 or float32 pixels, row 0 at the
        top; other dtypes are stored as float32."""
        a = _pixels(pixels, 3, "probe pixels")
        p = S.Probe(int(frame), int(time_us), NO_CAMERA if camera is None else int(camera),
                    _code(pseq.pseq_mapping_from_name, mapping, "mapping"), a.shape[1], a.shape[0], a.shape[2],
                    _PIXEL_TYPES[a.dtype], 0x1 if ground_truth else 0, S.c_double3(*position),
                    S.c_double4(*orientation), float(axis_z), a.ctypes.data)
        self._check(pseq.pseq_write_probe(self._handle(), C.byref(p)))

    def probe_set(self, pixels, z, positions, *, mapping="latlong", axis_origin=(0, 0, 0),
                  axis_direction=(0, 0, 1), frames=None, orientations=None, sphere=None):
        """A probe set (spec/format.md §6.12): K slices as volume's, probes at
        any positions (K×3) and orientations, z their coordinate along the
        principal axis axis_origin + z·axis_direction (non-decreasing)."""
        self.volume(pixels, z, mapping=mapping, axis_origin=axis_origin, axis_direction=axis_direction,
                    frames=frames, positions=positions, orientations=orientations, sphere=sphere,
                    _write=pseq.pseq_write_probe_set)

    def volume(self, pixels, z, *, mapping="latlong", axis_origin=(0, 0, 0), axis_direction=(0, 0, 1),
               frames=None, positions=None, orientations=None, sphere=None, _write=None):
        """A probe volume from K×H×W×3 float16 or float32 slices (directions
        in the world frame) at strictly increasing axis positions z (K,
        metres). positions default to axis_origin + z·axis_direction,
        orientations to identity, frames to 0..K−1; sphere: a SphereView of
        the probes (None: no viewpoint offset)."""
        a = _pixels(pixels, 4, "volume pixels")
        k = a.shape[0]
        entries = np.zeros(k, S.VOLUME_ENTRY_DTYPE)
        entries["z"] = np.asarray(z, np.float64).reshape(k)
        entries["frame"] = np.arange(k) if frames is None else frames
        entries["position"] = (np.asarray(axis_origin, np.float64) + entries["z"][:, None] *
                               np.asarray(axis_direction, np.float64)) if positions is None else positions
        entries["orientation"] = (1, 0, 0, 0) if orientations is None else orientations
        view = (sphere or SphereView((0, 0), 0, 0, "orthographic", 0, 0)).to_c()
        v = S.Volume(_code(pseq.pseq_mapping_from_name, mapping, "mapping"), a.shape[2], a.shape[1], a.shape[3],
                     _PIXEL_TYPES[a.dtype], k, S.c_double3(*axis_origin), S.c_double3(*axis_direction), view,
                     entries.ctypes.data, a.ctypes.data)
        if _write:
            self._check(_write(self._handle(), C.byref(v)))
        else:
            self._check(pseq.pseq_write_volume(self._handle(), C.byref(v), CODEC_NONE))

    def gap(self, camera, reason, first_frame, count, time_us=0):
        code = {v: k for k, v in GAP_REASONS.items()}.get(reason)
        if code is None:
            raise ProbeseqError(INVALID_ARGUMENT, f"unknown gap reason {reason!r}")
        g = S.Gap(int(camera), code, int(first_frame), int(count), int(time_us))
        self._check(pseq.pseq_write_gap(self._handle(), C.byref(g)))

    # ---- end ----
    def finish(self):
        """Write the index and footer and move the file into place."""
        w = self._handle()
        if self._provenance:
            self.provenance({"tool": "probeseq (Python)", "version": text(pseq.pseq_version_string())})
        rc = pseq.pseq_writer_finish(w)
        try:
            self._check(rc)
        finally:
            self.close()

    def close(self):
        """Free the writer; an unfinished file is abandoned (nothing appears)."""
        if getattr(self, "_w", None):
            pseq.pseq_writer_close(C.byref(self._w))

    def __exit__(self, exc_type, *exc):
        if exc_type is None and self._w:
            self.finish()
        else:
            self.close()


def create(path, **options):
    """A Writer for a new container at `path` (see Writer for the options)."""
    return Writer(path, **options)
