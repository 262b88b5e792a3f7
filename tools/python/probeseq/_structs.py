"""ctypes mirrors of the C API's structs (libformat/pseq.h, pseq_records.h,
render/pseq_env.h): the library's in-memory types, not the file's bytes
(those stay in libpseq, spec/format.md). tests/python/abi.sh compares every
size and offset here with the C compiler's."""
import ctypes as C

c_double3 = C.c_double * 3
c_double4 = C.c_double * 4


class Init(C.Structure):
    _fields_ = [("size", C.c_size_t), ("alloc", C.c_void_p), ("free", C.c_void_p), ("user", C.c_void_p),
                ("max_record_bytes", C.c_uint64), ("max_records", C.c_uint64),
                ("max_image_side", C.c_uint32), ("max_items", C.c_uint32)]


class RecordInfo(C.Structure):
    _fields_ = [("offset", C.c_uint64), ("kind", C.c_uint16), ("flags", C.c_uint16), ("codec", C.c_uint8),
                ("camera", C.c_uint32), ("frame", C.c_int64), ("time_us", C.c_int64),
                ("stored_size", C.c_uint64), ("raw_size", C.c_uint64), ("payload_hash", C.c_uint64)]


class WriterOptions(C.Structure):
    _fields_ = [("size", C.c_size_t), ("codec", C.c_uint8), ("zstd_level", C.c_int), ("sync", C.c_uint32),
                ("flush_every", C.c_uint32), ("flags", C.c_uint32), ("zstd_workers", C.c_int)]


class Payload(C.Structure):
    _fields_ = [("data", C.c_void_p), ("size", C.c_size_t), ("owned", C.c_void_p)]


class Problem(C.Structure):
    _fields_ = [("offset", C.c_uint64), ("kind", C.c_uint16), ("code", C.c_int32), ("message", C.c_char_p)]


ProblemFn = C.CFUNCTYPE(None, C.c_void_p, C.POINTER(Problem))


class VerifyReport(C.Structure):
    _fields_ = [("records", C.c_uint64), ("bad_records", C.c_uint64), ("problems", C.c_uint64),
                ("unknown_kinds", C.c_uint64), ("has_index", C.c_int)]


class KV(C.Structure):
    _fields_ = [("key", C.c_char_p), ("value", C.c_char_p)]


class KVList(C.Structure):
    _fields_ = [("count", C.c_size_t), ("items", C.POINTER(KV)), ("storage_", C.c_void_p)]


class Camera(C.Structure):
    _fields_ = [("id", C.c_uint32), ("band", C.c_uint32), ("width", C.c_uint32), ("height", C.c_uint32),
                ("bit_depth", C.c_uint32), ("exposure_count", C.c_uint32), ("name", C.c_char * 32)]


class Exposure(C.Structure):
    _fields_ = [("time_s", C.c_double), ("gain", C.c_double), ("k", C.c_double)]


class SphereView(C.Structure):
    _fields_ = [("center_px", C.c_double * 2), ("radius_px", C.c_double), ("radius_m", C.c_double),
                ("viewing", C.c_uint32), ("distance_m", C.c_double), ("rim_exclude", C.c_double)]


class Calibration(C.Structure):
    _fields_ = [("camera", C.c_uint32), ("valid_from_frame", C.c_int64), ("width", C.c_uint32),
                ("height", C.c_uint32), ("exposure_count", C.c_uint32), ("exposures", C.POINTER(Exposure)),
                ("black_level", C.c_double), ("saturation_level", C.c_double),
                ("dark", C.POINTER(C.c_float)), ("flat", C.POINTER(C.c_float)), ("sphere", SphereView),
                ("reference_camera", C.c_uint32), ("alignment", c_double4)]


class RawFrame(C.Structure):
    _fields_ = [("camera", C.c_uint32), ("frame", C.c_int64), ("time_us", C.c_int64), ("width", C.c_uint32),
                ("height", C.c_uint32), ("exposure_count", C.c_uint32), ("exponent_bits", C.c_uint32),
                ("row_time_us", C.c_double), ("mantissa", C.c_void_p), ("exponent", C.c_void_p)]


class ExposureStack(C.Structure):
    _fields_ = [("camera", C.c_uint32), ("frame", C.c_int64), ("time_us", C.c_int64), ("width", C.c_uint32),
                ("height", C.c_uint32), ("exposure_count", C.c_uint32), ("sample_bits", C.c_uint32),
                ("samples", C.c_void_p)]


class Tracking(C.Structure):
    _fields_ = [("count", C.c_size_t), ("samples", C.c_void_p)]


class TrackingUncertaintyList(C.Structure):
    _fields_ = [("count", C.c_size_t), ("samples", C.c_void_p)]


class Probe(C.Structure):
    _fields_ = [("frame", C.c_int64), ("time_us", C.c_int64), ("camera", C.c_uint32), ("mapping", C.c_uint32),
                ("width", C.c_uint32), ("height", C.c_uint32), ("channels", C.c_uint32),
                ("pixel_type", C.c_uint32), ("flags", C.c_uint32), ("position", c_double3),
                ("orientation", c_double4), ("axis_z", C.c_double), ("pixels", C.c_void_p)]


class Volume(C.Structure):
    _fields_ = [("mapping", C.c_uint32), ("width", C.c_uint32), ("height", C.c_uint32), ("channels", C.c_uint32),
                ("pixel_type", C.c_uint32), ("count", C.c_uint32), ("axis_origin", c_double3),
                ("axis_direction", c_double3), ("sphere", SphereView), ("entries", C.c_void_p),
                ("pixels", C.c_void_p)]


class VolumeCoded(C.Structure):
    _fields_ = [("volume", Volume), ("codec", C.c_uint32), ("block_count", C.c_uint32), ("blocks", C.c_void_p),
                ("data", C.c_void_p), ("data_size", C.c_uint64), ("error", C.c_double)]


class Gap(C.Structure):
    _fields_ = [("camera", C.c_uint32), ("reason", C.c_uint32), ("first_frame", C.c_int64), ("count", C.c_int64),
                ("time_us", C.c_int64)]


class Placement(C.Structure):
    _fields_ = [("translate", c_double3), ("rotate", c_double4), ("scale", C.c_double)]


class Env1DConfig(C.Structure):
    _fields_ = [("size", C.c_size_t), ("mode", C.c_int), ("probe_by_point", C.c_int), ("probe", C.c_uint32),
                ("point", c_double3), ("placement", Placement), ("intensity", C.c_float)]


class Env3DSource(C.Structure):
    _fields_ = [("position", c_double3), ("radius_m", C.c_double)]


class Env3DConfig(C.Structure):
    _fields_ = [("size", C.c_size_t), ("k", C.c_uint32), ("angular_weight_m", C.c_double), ("focus_m", C.c_double),
                ("line_tolerance_m", C.c_double), ("placement", Placement), ("intensity", C.c_float),
                ("sources", C.POINTER(Env3DSource)), ("source_count", C.c_size_t), ("focus_capture", C.c_double),
                ("find_sources", C.c_int)]


# The C structs compared by tests/python/abi.sh, by their C names.
C_NAMES = {"pseq_init_t": Init, "pseq_record_info_t": RecordInfo, "pseq_writer_options_t": WriterOptions,
           "pseq_payload_t": Payload, "pseq_problem_t": Problem, "pseq_verify_report_t": VerifyReport,
           "pseq_kv_t": KV, "pseq_kv_list_t": KVList, "pseq_camera_t": Camera, "pseq_exposure_t": Exposure,
           "pseq_sphere_view_t": SphereView, "pseq_calibration_t": Calibration, "pseq_raw_frame_t": RawFrame,
           "pseq_exposure_stack_t": ExposureStack, "pseq_tracking_t": Tracking,
           "pseq_tracking_uncertainty_list_t": TrackingUncertaintyList, "pseq_probe_t": Probe,
           "pseq_volume_t": Volume, "pseq_volume_coded_t": VolumeCoded, "pseq_gap_t": Gap,
           "pseq_placement_t": Placement, "pseq_env1d_config_t": Env1DConfig,
           "pseq_env3d_source_t": Env3DSource, "pseq_env3d_config_t": Env3DConfig}

# numpy views of the C arrays the records hand out (pseq_records.h).
import numpy as _np  # noqa: E402

TRACKING_DTYPE = _np.dtype([("frame", "<i8"), ("time_us", "<i8"), ("position", "<f8", (3,)),
                            ("orientation", "<f8", (4,)), ("quality", "<f8")])     # pseq_tracking_sample_t
TRACKING_UNCERTAINTY_DTYPE = _np.dtype([("frame", "<i8"), ("time_us", "<i8"), ("position_cov", "<f8", (6,)),
                                        ("rotation_cov", "<f8", (6,)), ("rms_rad", "<f8"), ("sightings", "<u4"),
                                        ("reserved", "<u4")])               # pseq_tracking_uncertainty_t
VOLUME_ENTRY_DTYPE = _np.dtype([("z", "<f8"), ("frame", "<i8"), ("position", "<f8", (3,)),
                                ("orientation", "<f8", (4,))])                     # pseq_volume_entry_t
EXPOSURE_DTYPE = _np.dtype([("time_s", "<f8"), ("gain", "<f8"), ("k", "<f8")])   # pseq_exposure_t
VOLUME_BLOCK_DTYPE = _np.dtype([("first_slice", "<u4"), ("slice_count", "<u4"), ("offset", "<u8"),
                                ("size", "<u8"), ("reserved", "<u8")])              # pseq_volume_block_t
C_DTYPES = {"pseq_tracking_sample_t": TRACKING_DTYPE, "pseq_tracking_uncertainty_t": TRACKING_UNCERTAINTY_DTYPE, "pseq_volume_entry_t": VOLUME_ENTRY_DTYPE,
            "pseq_exposure_t": EXPOSURE_DTYPE, "pseq_volume_block_t": VOLUME_BLOCK_DTYPE}
