"""The typed records of a container as plain Python objects with numpy
arrays (pseq_records.h; byte layouts spec/format.md §6). Each `from_c`
copies what it needs out of a parsed payload, which the caller releases
afterwards; only the probe volume is kept mapped (volume.py)."""
import ctypes as C
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from . import _structs as S
from ._lib import pseq, text
from .errors import ProbeseqError

NO_CAMERA = 0xFFFFFFFF
NO_FRAME = -(1 << 63)
BANDS = ("mono", "red", "green", "blue")                                  # PSEQ_BAND_*
GAP_REASONS = {1: "dropped", 2: "duplicate", 3: "out-of-order", 4: "truncated"}  # PSEQ_GAP_*
VIEWINGS = ("orthographic", "perspective")                                # PSEQ_VIEW_*
MAP_SPHERE_VIEW = 5                                                       # PSEQ_MAP_SPHERE_VIEW
PROBE_GROUND_TRUTH, PROBE_ASSEMBLED = 0x1, 0x2                           # PSEQ_PROBE_*
PIXEL_DTYPES = {1: np.float16, 2: np.float32}                            # PSEQ_PIXEL_HALF, _FLOAT


def copy_array(address, dtype, shape):
    """An owned numpy array of `shape` copied from C memory at `address`."""
    a = np.empty(shape, dtype)
    if a.nbytes:
        C.memmove(a.ctypes.data, address, a.nbytes)
    return a


def mapping_name(m):
    return text(pseq.pseq_mapping_name(m)) or f"mapping-{m}"


def pixel_type_name(t):
    return text(pseq.pseq_pixel_type_name(t)) or f"pixel-{t}"


def optional_camera(c):
    return None if c == NO_CAMERA else c


def pixels_from_c(address, pixel_type, height, width, channels):
    """Pixels as float16/float32 arrays in their own type; RGB9E5 and RGBE
    decoded to float32 by libpseq (spec/format.md §7)."""
    shape = (height, width, channels)
    if pixel_type in PIXEL_DTYPES:
        return copy_array(address, PIXEL_DTYPES[pixel_type], shape)
    out = np.empty(shape, np.float32)
    rc = pseq.pseq_pixels_decode(pixel_type, channels, address, height * width, out.ctypes.data)
    if rc:
        raise ProbeseqError(rc, f"pixel type {pixel_type_name(pixel_type)}: {text(pseq.pseq_strerror(rc))}")
    return out


@dataclass
class SphereView:
    """How a camera sees the mirror sphere (spec/conventions.md §3)."""
    center_px: tuple
    radius_px: float
    radius_m: float
    viewing: str
    distance_m: float
    rim_exclude: float

    @classmethod
    def from_c(cls, s):
        return cls(tuple(s.center_px), s.radius_px, s.radius_m,
                   VIEWINGS[s.viewing] if s.viewing < len(VIEWINGS) else str(s.viewing), s.distance_m, s.rim_exclude)

    def to_c(self):
        return S.SphereView((C.c_double * 2)(*self.center_px), self.radius_px, self.radius_m,
                            VIEWINGS.index(self.viewing), self.distance_m, self.rim_exclude)


@dataclass
class Camera:
    id: int
    band: str
    width: int
    height: int
    bit_depth: int
    exposure_count: int
    name: str

    @classmethod
    def from_c(cls, c):
        return cls(c.id, BANDS[c.band] if c.band < len(BANDS) else str(c.band), c.width, c.height, c.bit_depth,
                   c.exposure_count, text(c.name))


@dataclass
class Calibration:
    camera: int
    valid_from_frame: int
    width: int
    height: int
    exposures: np.ndarray          # structured: time_s, gain, k (Eq. 3)
    black_level: float
    saturation_level: float
    dark: Optional[np.ndarray]     # (exposures, height, width) float32 DN offsets
    flat: Optional[np.ndarray]     # (height, width) float32 gain
    sphere: SphereView
    reference_camera: int
    alignment: tuple               # unit quaternion (w, x, y, z)

    @classmethod
    def from_c(cls, c):
        n, h, w = c.exposure_count, c.height, c.width
        exposures = copy_array(C.cast(c.exposures, C.c_void_p).value, S.EXPOSURE_DTYPE, (n,)) if n else \
            np.empty(0, S.EXPOSURE_DTYPE)
        dark = copy_array(C.cast(c.dark, C.c_void_p).value, np.float32, (n, h, w)) if c.dark else None
        flat = copy_array(C.cast(c.flat, C.c_void_p).value, np.float32, (h, w)) if c.flat else None
        return cls(c.camera, c.valid_from_frame, w, h, exposures, c.black_level, c.saturation_level, dark, flat,
                   SphereView.from_c(c.sphere), c.reference_camera, tuple(c.alignment))


@dataclass
class RawFrame:
    """A raw frame's planes: the 8-bit mantissa and the exponent (which
    exposure each mantissa came from, unpacked to one uint8 per pixel), with
    the exposure table of the calibration in force at the frame (Eq. 3:
    radiance = (mantissa − black) · exposures['k'][exponent])."""
    camera: int
    frame: int
    time_us: int
    row_time_us: float
    exposure_count: int
    exponent_bits: int
    mantissa: np.ndarray
    exponent: np.ndarray
    exposures: Optional[np.ndarray] = None

    @classmethod
    def from_c(cls, f):
        h, w = f.height, f.width
        mantissa = copy_array(f.mantissa, np.uint8, (h, w))
        exponent = np.empty((h, w), np.uint8)
        stride = pseq.pseq_exponent_stride(w, f.exponent_bits)
        for y in range(h):
            pseq.pseq_exponent_unpack_row(f.exponent + y * stride, w, f.exponent_bits,
                                          exponent.ctypes.data + y * w)
        return cls(f.camera, f.frame, f.time_us, f.row_time_us, f.exposure_count, f.exponent_bits, mantissa,
                   exponent)


@dataclass
class ExposureStack:
    camera: int
    frame: int
    time_us: int
    samples: np.ndarray   # (exposures, height, width) uint8 or uint16

    @classmethod
    def from_c(cls, s):
        dtype = np.uint8 if s.sample_bits == 8 else np.dtype("<u2")
        return cls(s.camera, s.frame, s.time_us,
                   copy_array(s.samples, dtype, (s.exposure_count, s.height, s.width)))


@dataclass
class Probe:
    """An assembled HDR light probe; pixels (height, width, channels), row 0
    at the top, float16/float32 as stored (RGB9E5 and RGBE decoded to float32)."""
    frame: int
    time_us: int
    camera: Optional[int]
    mapping: str
    pixel_type: str
    flags: int
    position: tuple
    orientation: tuple
    axis_z: float
    pixels: np.ndarray
    sphere: Optional[SphereView] = None  # sphere-view probes: how its pixels map to directions (§6.7)

    @property
    def ground_truth(self):
        return bool(self.flags & PROBE_GROUND_TRUTH)

    @classmethod
    def from_c(cls, p):
        return cls(p.frame, p.time_us, optional_camera(p.camera), mapping_name(p.mapping),
                   pixel_type_name(p.pixel_type), p.flags, tuple(p.position), tuple(p.orientation), p.axis_z,
                   pixels_from_c(p.pixels, p.pixel_type, p.height, p.width, p.channels))


@dataclass
class Gap:
    camera: int
    reason: str
    first_frame: int
    count: int
    time_us: int

    @classmethod
    def from_c(cls, g):
        return cls(g.camera, GAP_REASONS.get(g.reason, str(g.reason)), g.first_frame, g.count, g.time_us)


def tracking_from_c(t):
    return copy_array(t.samples, S.TRACKING_DTYPE, (t.count,))


def tracking_uncertainty_from_c(t):
    return copy_array(t.samples, S.TRACKING_UNCERTAINTY_DTYPE, (t.count,))


@dataclass
class Record:
    """What the index says about one record (pseq_record_info_t)."""
    index: int
    kind: str            # "probe", "raw-frame", ...; "unknown-300" for kinds this library does not know
    kind_code: int
    flags: int
    codec: int           # 0 none, 1 zstd
    camera: Optional[int]
    frame: Optional[int]
    time_us: int
    offset: int
    stored_size: int
    raw_size: int
    payload_hash: int = field(repr=False)

    @classmethod
    def from_c(cls, i, r):
        kind = text(pseq.pseq_kind_name(r.kind)) or f"unknown-{r.kind}"
        return cls(i, kind, r.kind, r.flags, r.codec, optional_camera(r.camera),
                   None if r.frame == NO_FRAME else r.frame, r.time_us, r.offset, r.stored_size, r.raw_size,
                   r.payload_hash)
