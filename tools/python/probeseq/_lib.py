"""Loading the C libraries and declaring the functions the package calls.
libpseq (the container and its wavelet codec) is the installed shared
library; the lookups are the module pseq-python (pkglibdir: libpseq-render
linked into it, since that library is not installed). They are searched in
PROBESEQ_LIBRARY_PATH (colon-separated folders: the build tree's .libs for
tests), then where `make install` put them, then by the dynamic linker.
ctypes releases the GIL for every call."""
import ctypes as C
import os

from . import _structs as S
from .errors import ProbeseqError

_P = C.POINTER
_vp, _cp, _sz, _u16, _u32, _i32, _i64, _u64 = (C.c_void_p, C.c_char_p, C.c_size_t, C.c_uint16, C.c_uint32,
                                                C.c_int32, C.c_int64, C.c_uint64)


def _search_path():
    env = os.environ.get("PROBESEQ_LIBRARY_PATH")
    if env:
        return [d for d in env.split(os.pathsep) if d]
    try:
        from . import _install
        return list(_install.LIBRARY_PATH)
    except ImportError:
        return []


def _load(filename):
    for folder in _search_path():
        path = os.path.join(folder, filename)
        if os.path.exists(path):
            return C.CDLL(path)
    try:
        return C.CDLL(filename)
    except OSError as e:
        raise ImportError(f"probeseq: cannot load {filename} ({e}); set PROBESEQ_LIBRARY_PATH to its folder") from e


def _declare(lib, table):
    for name, restype, argtypes in table:
        f = getattr(lib, name)
        f.restype, f.argtypes = restype, argtypes


# libpseq first: the module below needs it and finds it loaded by its soname.
pseq = _load("libpseq.so.1")
_declare(pseq, [
    ("pseq_strerror", _cp, [_i32]),
    ("pseq_version_string", _cp, []),
    ("pseq_kind_name", _cp, [_u16]),
    ("pseq_reader_open_memory", _i32, [_P(_vp), _vp, _sz, _P(S.Init), _u32]),
    ("pseq_reader_close", None, [_P(_vp)]),
    ("pseq_reader_message", _cp, [_vp]),
    ("pseq_reader_version", None, [_vp, _P(_u16), _P(_u16)]),
    ("pseq_reader_count", _sz, [_vp]),
    ("pseq_reader_info", _i32, [_vp, _sz, _P(S.RecordInfo)]),
    ("pseq_reader_map", _i32, [_vp, _sz, _P(_vp), _P(_sz)]),
    ("pseq_reader_load", _i32, [_vp, _sz, _P(S.Payload)]),
    ("pseq_payload_release", None, [_vp, _P(S.Payload)]),
    ("pseq_parse_any", _i32, [_u16, _P(S.Payload), _P(S.Init)]),
    ("pseq_read_kv", _i32, [_vp, _sz, _P(S.KVList)]),
    ("pseq_kv_list_free", None, [_vp, _P(S.KVList)]),
    ("pseq_parse_camera", _i32, [_P(S.Payload), _P(S.Camera)]),
    ("pseq_parse_calibration", _i32, [_P(S.Payload), _P(S.Calibration)]),
    ("pseq_find_calibration", _i32, [_vp, _u32, _i64, _P(_sz)]),
    ("pseq_parse_raw_frame", _i32, [_P(S.Payload), _P(S.RawFrame)]),
    ("pseq_exponent_unpack_row", None, [_vp, _u32, _u32, _vp]),
    ("pseq_exponent_stride", _sz, [_u32, _u32]),
    ("pseq_parse_exposure_stack", _i32, [_P(S.Payload), _P(S.ExposureStack)]),
    ("pseq_parse_tracking", _i32, [_P(S.Payload), _P(S.Tracking)]),
    ("pseq_parse_tracking_uncertainty", _i32, [_P(S.Payload), _P(S.TrackingUncertaintyList)]),
    ("pseq_parse_probe", _i32, [_P(S.Payload), _P(S.Probe)]),
    ("pseq_probe_sphere_view", _i32, [_vp, _P(S.Probe), _P(S.SphereView)]),
    ("pseq_pixel_bytes", _sz, [_u32, _u32, _u64]),
    ("pseq_pixels_decode", _i32, [_u32, _u32, _vp, _sz, _vp]),
    ("pseq_pixel_type_name", _cp, [_u32]),
    ("pseq_pixel_type_from_name", _i32, [_cp, _P(_u32)]),
    ("pseq_mapping_name", _cp, [_u32]),
    ("pseq_mapping_from_name", _i32, [_cp, _P(_u32)]),
    ("pseq_parse_volume", _i32, [_P(S.Payload), _P(S.Volume)]),
    ("pseq_volume_slice_bytes", _sz, [_P(S.Volume)]),
    ("pseq_parse_probe_set", _i32, [_P(S.Payload), _P(S.Volume)]),
    ("pseq_parse_volume_coded", _i32, [_P(S.Payload), _P(S.VolumeCoded)]),
    ("pseq_parse_gap", _i32, [_P(S.Payload), _P(S.Gap)]),
    ("pseq_verify", _i32, [_cp, _P(S.Init), S.ProblemFn, _vp, _P(S.VerifyReport)]),
    ("pseq_writer_open", _i32, [_P(_vp), _cp, _P(S.Init), _P(S.WriterOptions)]),
    ("pseq_writer_finish", _i32, [_vp]),
    ("pseq_writer_close", None, [_P(_vp)]),
    ("pseq_writer_message", _cp, [_vp]),
    ("pseq_write_session", _i32, [_vp, _P(S.KV), _sz]),
    ("pseq_write_provenance", _i32, [_vp, _P(S.KV), _sz]),
    ("pseq_write_camera", _i32, [_vp, _P(S.Camera)]),
    ("pseq_write_tracking", _i32, [_vp, _vp, _sz]),
    ("pseq_write_probe", _i32, [_vp, _P(S.Probe)]),
    ("pseq_write_volume", _i32, [_vp, _P(S.Volume), C.c_int]),
    ("pseq_write_probe_set", _i32, [_vp, _P(S.Volume)]),
    ("pseq_write_gap", _i32, [_vp, _P(S.Gap)]),
    ("pseq_wavelet_decode", _i32, [_vp, _sz, _u32, _u32, _u32, _u32, _vp]),
])

# Exactly what tools/python/local.mk exports from the module.
render = _load("pseq-python.so")
_declare(render, [
    ("pseq_env_volume_open", _i32, [_P(_vp), _cp, _u32, _u32]),
    ("pseq_env_volume_close", None, [_P(_vp)]),
    ("pseq_env_volume_message", _cp, [_vp]),
    ("pseq_env_mode_from_name", _i32, [_cp, _P(C.c_int)]),
    ("pseq_env1d_create", _i32, [_P(_vp), _vp, _P(S.Env1DConfig), C.c_char_p]),
    ("pseq_env1d_destroy", None, [_P(_vp)]),
    ("pseq_environment1d_batch", None, [_vp, _sz, _vp, _vp, _vp]),
    ("pseq_env1d_probe_at", _u32, [_vp, _vp]),
    ("pseq_env1d_apparent_viewpoint", None, [_vp, _vp, _vp, _vp]),
    ("pseq_env3d_open", _i32, [_P(_vp), _cp, _u32, _u32, _P(S.Env3DConfig)]),
    ("pseq_env3d_close", None, [_P(_vp)]),
    ("pseq_env3d_message", _cp, [_vp]),
    ("pseq_env3d_is_single_path", C.c_int, [_vp]),
    ("pseq_environment3d_batch", None, [_vp, _sz, _vp, _vp, _vp]),
])


def text(b):
    return b.decode("utf-8", "replace") if b else ""


def check(code, message=None, path=None):
    """Raise ProbeseqError for a failing code, with the handle's message."""
    if code:
        raise ProbeseqError(code, message or text(pseq.pseq_strerror(code)), path)


class Closing:
    """close() at the end of a `with` block and when garbage-collected."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()
