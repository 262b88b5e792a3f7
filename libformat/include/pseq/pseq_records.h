/* pseq_records.h — typed helpers for every record kind of the container.
 *
 * Each kind has a plain struct. `pseq_write_<kind>(w, &s)` encodes it and
 * appends it as one record; `pseq_parse_<kind>(payload, &s)` checks a loaded
 * payload's layout (bounds, sizes, alignment, limits) and fills the struct
 * with pointers INTO the payload: borrowed for as long as the payload lives
 * (pseq_payload_release, or pseq_reader_close for mapped payloads).
 * `pseq_read_<kind>` combines pseq_reader_load and parse.
 *
 * Byte layouts: spec/format.md §6. Array members point at little-endian data
 * laid out exactly as the C types below (checked by static assertions), so on
 * the little-endian hosts the library supports they are used in place.
 */
#ifndef PSEQ_RECORDS_H
#define PSEQ_RECORDS_H

#include "pseq.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- session and provenance: ordered key/value text (UTF-8). ---- */
typedef struct pseq_kv {
    const char *key;   /* NUL-terminated */
    const char *value; /* NUL-terminated */
} pseq_kv_t;

typedef struct pseq_kv_list {
    size_t count;
    const pseq_kv_t *items; /* parse: owned by the list; free with pseq_kv_list_free */
    void *storage_;
} pseq_kv_list_t;

/* Recommended session keys: name, date, place, rig, operator, software, notes.
 * Recommended provenance keys: tool, version, command, options, inputs, time. */
PSEQ_EXPORT pseq_result_t pseq_write_session(pseq_writer_t *w, const pseq_kv_t *items, size_t count);
PSEQ_EXPORT pseq_result_t pseq_write_provenance(pseq_writer_t *w, const pseq_kv_t *items, size_t count);
/* Read a session or provenance record; `list` allocated with the reader's allocator. */
PSEQ_EXPORT pseq_result_t pseq_read_kv(pseq_reader_t *r, size_t i, pseq_kv_list_t *list);
PSEQ_EXPORT void pseq_kv_list_free(pseq_reader_t *r, pseq_kv_list_t *list);
/* The value for `key`, or NULL. */
PSEQ_EXPORT const char *pseq_kv_get(const pseq_kv_list_t *list, const char *key);

/* ---- camera: one per sensor. ---- */
enum { PSEQ_BAND_MONO = 0, PSEQ_BAND_RED = 1, PSEQ_BAND_GREEN = 2, PSEQ_BAND_BLUE = 3 };
typedef struct pseq_camera {
    uint32_t id;             /* camera id used by every per-camera record */
    uint32_t band;           /* PSEQ_BAND_* */
    uint32_t width, height;  /* pixels */
    uint32_t bit_depth;      /* mantissa bits (8) */
    uint32_t exposure_count; /* N */
    char name[32];           /* NUL-terminated, e.g. "red" */
} pseq_camera_t;
PSEQ_EXPORT pseq_result_t pseq_write_camera(pseq_writer_t *w, const pseq_camera_t *c);
PSEQ_EXPORT pseq_result_t pseq_parse_camera(const pseq_payload_t *p, pseq_camera_t *c);
PSEQ_EXPORT pseq_result_t pseq_read_camera(pseq_reader_t *r, size_t i, pseq_camera_t *c);

/* ---- calibration: per camera, valid from a frame on. ---- */
typedef struct pseq_exposure {
    double time_s; /* T_j, seconds */
    double gain;   /* analogue gain of the readout (1 or 4) */
    double k;      /* Eq. 3 factor: radiance per mantissa DN, ∝ 1/(T_j·gain) */
} pseq_exposure_t;

enum { PSEQ_VIEW_ORTHOGRAPHIC = 0, PSEQ_VIEW_PERSPECTIVE = 1 };

/* How the camera sees the mirror sphere (spec/conventions.md §3). */
typedef struct pseq_sphere_view {
    double center_px[2];    /* sphere centre in the image (x right, y down; pixel centres at +0.5) */
    double radius_px;       /* radius of the sphere's outline in the image */
    double radius_m;        /* physical radius of the sphere */
    uint32_t viewing;       /* PSEQ_VIEW_* */
    double distance_m;      /* perspective: camera centre to sphere centre */
    double rim_exclude;     /* fraction of radius_px near the rim treated as unreliable (e.g. 0.02) */
} pseq_sphere_view_t;

typedef struct pseq_calibration {
    uint32_t camera;
    int64_t valid_from_frame;  /* holds from this frame until a later calibration */
    uint32_t width, height;
    uint32_t exposure_count;
    const pseq_exposure_t *exposures; /* [exposure_count] */
    double black_level;        /* DN subtracted from every mantissa */
    double saturation_level;   /* DN at and above which a readout is saturated */
    const float *dark;         /* [exposure_count][height][width] DN offsets, or NULL */
    const float *flat;         /* [height][width] multiplicative gain (mean 1), or NULL */
    pseq_sphere_view_t sphere;
    uint32_t reference_camera; /* the channel others are aligned to */
    double alignment[4];       /* unit quaternion (w,x,y,z) rotating this channel's rig
                                  directions onto the reference channel's */
} pseq_calibration_t;
PSEQ_EXPORT pseq_result_t pseq_write_calibration(pseq_writer_t *w, const pseq_calibration_t *c);
PSEQ_EXPORT pseq_result_t pseq_parse_calibration(const pseq_payload_t *p, pseq_calibration_t *c);
/* The calibration of `camera` that holds at `frame` (the latest valid_from_frame
 * <= frame); PSEQ_ERR_NOT_FOUND if none. *index receives the record index. */
PSEQ_EXPORT pseq_result_t pseq_find_calibration(const pseq_reader_t *r, uint32_t camera,
                                                int64_t frame, size_t *index);

/* ---- raw frame: mantissa plane and packed exponent plane. ---- */
typedef struct pseq_raw_frame {
    uint32_t camera;
    int64_t frame;
    int64_t time_us;          /* start of the frame's first row */
    uint32_t width, height;
    uint32_t exposure_count;  /* N: exponents lie in 0..N-1 */
    uint32_t exponent_bits;   /* 4 (two pixels per byte) or 8 */
    double row_time_us;       /* rolling shutter: row y starts at time_us + y·row_time_us */
    const uint8_t *mantissa;  /* [height][width] */
    const uint8_t *exponent;  /* [height][pseq_exponent_stride(width, bits)] */
} pseq_raw_frame_t;
/* Bytes per row of a packed exponent plane. */
PSEQ_EXPORT size_t pseq_exponent_stride(uint32_t width, uint32_t exponent_bits);
/* Exponent of pixel x in one packed row (4 bits: even x in the low nibble). */
static inline unsigned pseq_exponent_at(const uint8_t *row, uint32_t x, uint32_t bits)
{
    return bits == 8 ? row[x] : (unsigned)((row[x >> 1] >> ((x & 1u) * 4u)) & 0xFu);
}
/* Pack `width` exponents (each < 2^bits) into one row; unpack the reverse. */
PSEQ_EXPORT void pseq_exponent_pack_row(const uint8_t *exponents, uint32_t width, uint32_t bits,
                                        uint8_t *row);
PSEQ_EXPORT void pseq_exponent_unpack_row(const uint8_t *row, uint32_t width, uint32_t bits,
                                          uint8_t *exponents);
/* Raw frames are written with the writer's codec; parse checks every exponent < N
 * only in pseq_verify (it is O(pixels)). */
PSEQ_EXPORT pseq_result_t pseq_write_raw_frame(pseq_writer_t *w, const pseq_raw_frame_t *f);
PSEQ_EXPORT pseq_result_t pseq_parse_raw_frame(const pseq_payload_t *p, pseq_raw_frame_t *f);
/* Stage a raw frame's record in `e` (pseq.h, "Records encoded away from the
 * writer"): the same record as pseq_write_raw_frame, to be compressed and
 * appended later. */
PSEQ_EXPORT pseq_result_t pseq_stage_raw_frame(pseq_encoded_t *e, const pseq_raw_frame_t *f);
/* The same without a copy where f's planes lie as the raw camera stream
 * carries them: the exponent plane right after the mantissa plane, whose
 * size is a multiple of 64, and `fixed` the 64 writable bytes right before
 * the mantissa. The record's payload is then those 64 bytes (overwritten
 * with its fixed part) and both planes where they are (§6.4's layout),
 * lent until pseq_encoded_compress returns. PSEQ_ERR_UNSUPPORTED where the
 * planes do not lie so (nothing is staged: stage a copy). */
PSEQ_EXPORT pseq_result_t pseq_stage_raw_frame_in_place(pseq_encoded_t *e, const pseq_raw_frame_t *f,
                                                        uint8_t *fixed);

/* ---- exposure stack: all N readouts of a frame (Eq. 2 path, tests). ---- */
typedef struct pseq_exposure_stack {
    uint32_t camera;
    int64_t frame;
    int64_t time_us;
    uint32_t width, height;
    uint32_t exposure_count;
    uint32_t sample_bits;  /* 8 or 16 */
    const void *samples;   /* [exposure_count][height][width] of uint8_t or uint16_t */
} pseq_exposure_stack_t;
PSEQ_EXPORT pseq_result_t pseq_write_exposure_stack(pseq_writer_t *w, const pseq_exposure_stack_t *s);
PSEQ_EXPORT pseq_result_t pseq_parse_exposure_stack(const pseq_payload_t *p, pseq_exposure_stack_t *s);

/* ---- tracking: a block of pose samples of the rig. ---- */
typedef struct pseq_tracking_sample {
    int64_t frame;          /* PSEQ_NO_FRAME when not tied to an image frame */
    int64_t time_us;
    double position[3];     /* rig origin (sphere centre) in world metres */
    double orientation[4];  /* unit quaternion (w,x,y,z): rig → world */
    double quality;         /* 0..1, tracker confidence; 1 = exact */
} pseq_tracking_sample_t;   /* 80 bytes, the file layout */
typedef struct pseq_tracking {
    size_t count;
    const pseq_tracking_sample_t *samples; /* [count], in time order */
} pseq_tracking_t;
PSEQ_EXPORT pseq_result_t pseq_write_tracking(pseq_writer_t *w, const pseq_tracking_sample_t *samples,
                                              size_t count);
PSEQ_EXPORT pseq_result_t pseq_parse_tracking(const pseq_payload_t *p, pseq_tracking_t *t);

/* ---- tracking-uncertainty (15): how well estimated tracking (pseq track)
 * knows each sample; the samples pair with the tracking samples of the same
 * frame and time. ---- */
typedef struct pseq_tracking_uncertainty {
    int64_t frame;            /* as the tracking sample's */
    int64_t time_us;
    double position_cov[6];   /* m², world axes: xx xy xz yy yz zz */
    double rotation_cov[6];   /* rad², of the rotation vector of a small turn in world axes (same order) */
    double rms_rad;           /* RMS angular residual of the frame's landmark sightings */
    uint32_t sightings;       /* landmark sightings the estimate used */
    uint32_t reserved;        /* 0 */
} pseq_tracking_uncertainty_t; /* 128 bytes, the file layout */
typedef struct pseq_tracking_uncertainty_list {
    size_t count;
    const pseq_tracking_uncertainty_t *samples; /* [count], in time order */
} pseq_tracking_uncertainty_list_t;
PSEQ_EXPORT pseq_result_t pseq_write_tracking_uncertainty(pseq_writer_t *w, const pseq_tracking_uncertainty_t *samples,
                                                          size_t count);
PSEQ_EXPORT pseq_result_t pseq_parse_tracking_uncertainty(const pseq_payload_t *p,
                                                          pseq_tracking_uncertainty_list_t *t);

/* ---- probe: one assembled HDR light probe. ---- */
enum {
    PSEQ_MAP_LATLONG = 1,     /* OpenEXR envmap latlong orientation */
    PSEQ_MAP_OCTAHEDRAL = 2,  /* equal-area octahedral (Clarberg 2008) */
    PSEQ_MAP_ANGULAR = 3,     /* Debevec's angular map */
    PSEQ_MAP_MIRROR_BALL = 4, /* orthographic mirror ball, inscribed in the image */
    PSEQ_MAP_SPHERE_VIEW = 5  /* probes only: the mirror sphere as the probe's camera imaged it; pixel ↔
                                 direction by the sphere view of that camera's calibration in force at the
                                 probe's frame (pseq_probe_sphere_view, spec/format.md §6.7) */
};
enum {
    PSEQ_PIXEL_HALF = 1,   /* IEEE binary16 per channel */
    PSEQ_PIXEL_FLOAT = 2,  /* IEEE binary32 per channel */
    PSEQ_PIXEL_RGB9E5 = 3, /* shared exponent, 4 bytes per RGB pixel */
    PSEQ_PIXEL_RGBE = 4    /* Ward's RGBE, 4 bytes per RGB pixel */
};
#define PSEQ_PROBE_GROUND_TRUTH 0x1u /* noise-free radiance from the simulator */
#define PSEQ_PROBE_ASSEMBLED 0x2u    /* derived by pseq assemble (world directions); replaced when re-assembled */

typedef struct pseq_probe {
    int64_t frame;
    int64_t time_us;
    uint32_t camera;        /* PSEQ_NO_CAMERA for an RGB probe */
    uint32_t mapping;       /* PSEQ_MAP_* */
    uint32_t width, height;
    uint32_t channels;      /* 3 (RGB) or 1 */
    uint32_t pixel_type;    /* PSEQ_PIXEL_* */
    uint32_t flags;         /* PSEQ_PROBE_* */
    double position[3];     /* world position of the sphere centre, metres */
    double orientation[4];  /* rig → world quaternion (w,x,y,z); identity if the
                               pixels are already in world directions */
    double axis_z;          /* position along the capture axis, metres (NaN if unknown) */
    const void *pixels;     /* [height][width][channels] of pixel_type; row 0 at the top */
} pseq_probe_t;
/* Bytes of a probe's or volume slice's pixels. */
PSEQ_EXPORT size_t pseq_pixel_bytes(uint32_t pixel_type, uint32_t channels, uint64_t pixel_count);
PSEQ_EXPORT pseq_result_t pseq_write_probe(pseq_writer_t *w, const pseq_probe_t *p);
PSEQ_EXPORT pseq_result_t pseq_parse_probe(const pseq_payload_t *p, pseq_probe_t *probe);
/* How a PSEQ_MAP_SPHERE_VIEW probe maps pixels to directions: the sphere view
 * of its camera's calibration in force at its frame (spec/format.md §6.7).
 * PSEQ_ERR_NOT_FOUND without such a calibration, PSEQ_ERR_CORRUPT when the
 * calibration's size is not the probe's or it has no sphere,
 * PSEQ_ERR_INVALID_ARGUMENT for a probe in another mapping. */
PSEQ_EXPORT pseq_result_t pseq_probe_sphere_view(pseq_reader_t *r, const pseq_probe_t *probe,
                                                 pseq_sphere_view_t *view);

/* ---- probe volume: I(φ, θ, z), laid out for mapped lookups. ---- */
typedef struct pseq_volume_entry {
    double z;               /* position along the axis, metres; strictly increasing */
    int64_t frame;          /* source frame */
    double position[3];     /* world position of the sphere centre */
    double orientation[4];  /* rig → world quaternion at capture (for the viewpoint offset) */
} pseq_volume_entry_t;      /* 72 bytes, the file layout */

typedef struct pseq_volume {
    uint32_t mapping;        /* PSEQ_MAP_LATLONG or PSEQ_MAP_OCTAHEDRAL */
    uint32_t width, height;  /* of each slice */
    uint32_t channels;       /* 3 */
    uint32_t pixel_type;     /* PSEQ_PIXEL_FLOAT or PSEQ_PIXEL_HALF for mapped lookups */
    uint32_t count;          /* K slices */
    double axis_origin[3];   /* world point where z = 0 */
    double axis_direction[3];/* unit vector of increasing z */
    pseq_sphere_view_t sphere; /* how the probes were seen (viewpoint offset, spec/mirror-sphere.md) */
    const pseq_volume_entry_t *entries; /* [count] */
    const void *pixels;      /* [count][height][width][channels]; directions in world frame */
} pseq_volume_t;
/* Bytes of one slice. */
PSEQ_EXPORT size_t pseq_volume_slice_bytes(const pseq_volume_t *v);
/* Written with codec none unless the caller's header says otherwise, so that
 * renderers map it; pixels are 64-byte aligned in the file. */
PSEQ_EXPORT pseq_result_t pseq_write_volume(pseq_writer_t *w, const pseq_volume_t *v, int codec);
/* The same record written in pieces, so that memory stays bounded whatever
 * the volume's size: begin writes everything but the pixels (v->pixels is
 * ignored) and leaves the record open; the caller then puts exactly
 * v->count slices of pseq_volume_slice_bytes(v) bytes, in order, with
 * pseq_writer_put; end checks the amount (PSEQ_ERR_STATE if it is wrong,
 * the record staying open) and closes the record. `v` must be the same
 * description at begin and end. */
PSEQ_EXPORT pseq_result_t pseq_write_volume_begin(pseq_writer_t *w, const pseq_volume_t *v, int codec);
PSEQ_EXPORT pseq_result_t pseq_write_volume_end(pseq_writer_t *w, const pseq_volume_t *v);
/* The same record reserved (pseq_writer_reserve): everything but the pixels
 * is filled now, uncompressed; the caller fills exactly v->count slices in
 * order with pseq_writer_fill, other records being appended meanwhile, and
 * completes it with pseq_writer_fill_end. */
PSEQ_EXPORT pseq_result_t pseq_write_volume_reserve(pseq_writer_t *w, const pseq_volume_t *v);
PSEQ_EXPORT pseq_result_t pseq_parse_volume(const pseq_payload_t *p, pseq_volume_t *v);

/* ---- volume-coded: a probe volume stored by a transform codec. ----
 * The slices are coded in blocks of consecutive slices, each block's bytes
 * decodable alone (spec/format.md §6.10; the codec's bitstream §6.10.1 is
 * implemented by the converters of libpseq-export). Renderers decode it
 * into a volume first (pseq convert --volume-codec none). */
enum { PSEQ_VOLUME_CODEC_WAVELET = 1 /* 3-D CDF 9/7 wavelets, uniform quantization, zstd */ };

typedef struct pseq_volume_block {
    uint32_t first_slice;  /* the block holds slices first_slice .. first_slice + slice_count − 1 */
    uint32_t slice_count;
    uint64_t offset;       /* of its bytes within the record's data */
    uint64_t size;
    uint64_t reserved;     /* 0 */
} pseq_volume_block_t;     /* 32 bytes, the file layout */

typedef struct pseq_volume_coded {
    pseq_volume_t volume;  /* geometry, axis, sphere view and entries; pixels NULL, and
                              pixel_type the type the decoded slices are meant to take */
    uint32_t codec;        /* PSEQ_VOLUME_CODEC_* */
    uint32_t block_count;
    const pseq_volume_block_t *blocks; /* [block_count], in slice order, covering every slice once */
    const uint8_t *data;   /* block i: data + blocks[i].offset, blocks[i].size bytes */
    uint64_t data_size;
    double error;          /* relative RMSE of the decoded slices, as the encoder measured it (NaN: unknown) */
} pseq_volume_coded_t;
/* Written uncompressed (the blocks are). PSEQ_ERR_INVALID_ARGUMENT for blocks
 * that do not cover the slices in order or lie outside the data. */
PSEQ_EXPORT pseq_result_t pseq_write_volume_coded(pseq_writer_t *w, const pseq_volume_coded_t *v);
PSEQ_EXPORT pseq_result_t pseq_parse_volume_coded(const pseq_payload_t *p, pseq_volume_coded_t *v);

/* ---- light-tables: a volume's light sampling set-up, built once. ----
 * What a renderer derives from a probe volume alone to sample it as a light
 * (spec/environment1d.md §7): direction tables (piecewise-constant 2-D
 * distributions over a latitude-longitude grid of cells about `pole`) at
 * `count` positions along the axis plus one path-wide table, and the compact
 * sources triangulated from the probes. Keyed by the volume record's payload
 * hash and by a hash of the lookup and table options, so a renderer uses a
 * record only for the volume and options it was built from
 * (spec/format.md §6.11). libpseq checks the layout and the numbers; what
 * the key covers is the builder's (render/env_light.c). */
typedef struct pseq_light_source {
    double position[3];     /* scene metres */
    double radius_rad;      /* angular radius seen from the light's viewpoint, (0, π/2) */
    double power;           /* ∫ Y dω it adds, ≥ 0 */
} pseq_light_source_t;      /* 40 bytes, the file layout */
#define PSEQ_LIGHT_TABLES_SOURCES_SEARCHED 0x1u /* sources were looked for (source_count may be 0) */
typedef struct pseq_light_tables {
    uint32_t version;       /* of the builder that made them; another version is rebuilt */
    uint32_t flags;         /* PSEQ_LIGHT_TABLES_* */
    uint64_t volume_hash;   /* payload_hash of the volume record they were built from */
    uint64_t key;           /* the builder's hash of the lookup and table options */
    uint32_t count;         /* table positions along the axis, ≥ 1 */
    uint32_t nu, nv;        /* cells in azimuth (≥ 2) and polar angle (≥ 1) */
    uint32_t subsamples;    /* radiance taps per cell side the builder used */
    double origin[3];       /* axis point of z = 0 */
    double axis[3];         /* unit axis direction */
    double z_first, z_last; /* positions spread evenly over [z_first, z_last] */
    double pole[3];         /* unit polar axis of the cells */
    double global_weight;   /* [0, 1): share of the path-wide table */
    uint32_t source_count;  /* ≤ 64 */
    const float *conditional;            /* [count + 1][nv][nu] CDFs within rows; table `count` is path-wide */
    const float *marginal;               /* [count + 1][nv] CDFs over rows */
    const double *total;                 /* [count + 1] sampling weight of each table, ≥ 0 */
    const double *power;                 /* [count] ∫ Y dω at each position, ≥ 0 */
    const pseq_light_source_t *sources;  /* [source_count] */
} pseq_light_tables_t;
/* Written uncompressed, so that renderers map the tables in place. */
PSEQ_EXPORT pseq_result_t pseq_write_light_tables(pseq_writer_t *w, const pseq_light_tables_t *t);
PSEQ_EXPORT pseq_result_t pseq_parse_light_tables(const pseq_payload_t *p, pseq_light_tables_t *t);
/* ---- probe set: probes at arbitrary positions and orientations (§6.12). ----
 * The payload is a volume's (§6.8) under its own kind: the same fixed part,
 * entries and slices, but entries need not lie on the axis (several passes,
 * a grid, a handheld path) and their z, the coordinate along the set's
 * principal axis, need only be non-decreasing (passes cross). Lookups build
 * their spatial index when they open it (render/pseq_env3d.h). */
typedef pseq_volume_t pseq_probe_set_t;
/* Written with codec none (renderers map it); PSEQ_ERR_INVALID_ARGUMENT for
 * z decreasing or the volume writer's other refusals. */
PSEQ_EXPORT pseq_result_t pseq_write_probe_set(pseq_writer_t *w, const pseq_probe_set_t *s);
/* Reserved as pseq_write_volume_reserve is: slices filled in entry order with
 * pseq_writer_fill, completed with pseq_writer_fill_end. */
PSEQ_EXPORT pseq_result_t pseq_write_probe_set_reserve(pseq_writer_t *w, const pseq_probe_set_t *s);
/* Layout checks as pseq_parse_volume, z non-decreasing; pointers into p. */
PSEQ_EXPORT pseq_result_t pseq_parse_probe_set(const pseq_payload_t *p, pseq_probe_set_t *s);

/* ---- gap: frames a recorder did not receive as expected. ---- */
enum {
    PSEQ_GAP_DROPPED = 1,      /* frame numbers skipped */
    PSEQ_GAP_DUPLICATE = 2,    /* a frame number seen again (the copy is not stored) */
    PSEQ_GAP_OUT_OF_ORDER = 3, /* a frame older than the newest already stored */
    PSEQ_GAP_TRUNCATED = 4     /* the stream ended inside this frame */
};
typedef struct pseq_gap {
    uint32_t camera;
    uint32_t reason;      /* PSEQ_GAP_* */
    int64_t first_frame;
    int64_t count;        /* frames affected */
    int64_t time_us;      /* when it was noticed (stream time) */
} pseq_gap_t;
PSEQ_EXPORT pseq_result_t pseq_write_gap(pseq_writer_t *w, const pseq_gap_t *g);
PSEQ_EXPORT pseq_result_t pseq_parse_gap(const pseq_payload_t *p, pseq_gap_t *g);

/* Check a loaded payload of any known kind against its typed layout
 * (used by pseq_verify); PSEQ_OK for unknown kinds. */
PSEQ_EXPORT pseq_result_t pseq_parse_any(uint16_t kind, const pseq_payload_t *p, const pseq_init_t *limits);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_RECORDS_H */
