/* assemble.h — `pseq assemble`: the raw frames of a container (or probes
 * imported into it) become HDR light probes in world directions and one
 * probe volume I(φ, θ, z) along the fitted capture axis (the paper's
 * section 4; the steps are in capture/hdr.h, rig_cube.h, world_map.h and
 * path.h).
 *
 * The result is a new container holding every record of the input (copied
 * verbatim) except earlier assembly output, plus one probe record per frame
 * (flag PSEQ_PROBE_ASSEMBLED, world directions, identity orientation), one
 * volume record (codec none, so renderers map it) and a provenance record.
 * With `probe_set` the volume record is a probe-set record instead (kind 13,
 * spec/format.md §6.12): one entry per frame, for paths that are not lines.
 * It appears at its path only when complete; when it replaces the input, the
 * input stays as it was until the final rename.
 *
 * Memory is bounded by a few frames per thread plus the resampling tables of
 * one calibration, whatever the sequence length: frames are streamed in the
 * order of the volume, and each slice goes straight into the volume record,
 * reserved in the output before the first frame (pseq_writer_reserve), with
 * the probes following it.
 */
#ifndef PSEQ_ASSEMBLE_H
#define PSEQ_ASSEMBLE_H

#include <stdint.h>

#include "path.h"
#include "pseq.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
    PSEQ_HDR_EQ3 = 0,     /* mantissa and exponent planes, Eq. 3 (the paper's method) */
    PSEQ_HDR_EQ2 = 1,     /* exposure stacks, the highest unsaturated value (Eq. 2) */
    PSEQ_HDR_DEBEVEC = 2  /* exposure stacks, Debevec–Malik weighted merge */
};

typedef struct pseq_assemble_options {
    uint32_t mapping;       /* PSEQ_MAP_LATLONG (default if 0) or PSEQ_MAP_OCTAHEDRAL */
    uint32_t width, height; /* 0: from the sphere's size in the image */
    uint32_t pixel_type;    /* PSEQ_PIXEL_HALF (default if 0) or PSEQ_PIXEL_FLOAT */
    int method;             /* PSEQ_HDR_* */
    int threads;            /* 0: every core this process may use (pseq_cpu_count) */
    int no_fill;            /* leave the blind spot behind the sphere at 0 */
    int no_rolling;         /* no per-row rolling-shutter correction */
    int no_probes;          /* write the volume only, no per-frame probe records */
    int probe_set;          /* write a probe set (spec/format.md §6.12) instead of the 1D volume: every
                               frame its own entry, nothing merged, any path (no line assumed) */
    int duplicates;         /* PSEQ_DUPLICATES_* (path.h) */
    double merge_m;         /* near-duplicate distance along the axis; <= 0: automatic */
    double warn_deviation;  /* warn when RMS deviation > this fraction of the extent; <= 0: 0.05 */
    int probe_codec;        /* codec of the probe records: PSEQ_CODEC_NONE (default) or _ZSTD */
    int overwrite;          /* an existing output path may be replaced */
    int sync_never;         /* skip fsync (tests, scratch files) */
    const char *command;    /* the command line, for provenance (may be NULL) */
    /* Progress over frames and warnings; both may be NULL. Progress comes
     * in order, one call at a time, from whichever of the threads writes. */
    void (*progress)(void *user, uint64_t done, uint64_t total);
    void (*warn)(void *user, const char *message);
    void *user;
    /* Asked with the estimate once the output's size is known, before any
     * table or output is made; refusing makes pseq_assemble return
     * PSEQ_ERR_LIMIT with its line. May be NULL. */
    pseq_preflight_fn preflight;
    void *preflight_user;
} pseq_assemble_options_t;

typedef struct pseq_assemble_report {
    uint64_t frames;         /* probes assembled */
    uint64_t slices;         /* slices of the volume */
    uint64_t copied;         /* records carried over from the input */
    uint32_t mapping, width, height, pixel_type;
    uint32_t cube_size;      /* face size of the intermediate cube */
    uint64_t taps;           /* weights in the resampling table */
    uint64_t saturated;      /* pixels with every exposure saturated (lower bounds); Eq. 3 counts
                                only the pixels the probes read (inside the sphere, off its rim) */
    uint64_t bad_exponents;  /* exponents naming no exposure, among the same pixels */
    uint64_t clamped;        /* half output: values above 65504, clamped */
    uint64_t hole_texels;    /* cube texels filled (the blind spot), per channel, last table */
    uint64_t rolling_frames; /* frames with the rolling-shutter correction on */
    pseq_axis_t axis;
    double merge_m;
    double seconds;          /* wall time of the whole run */
    double frame_seconds;    /* wall time from the first frame to the last */
    double table_seconds;    /* of that, building resampling tables (once per calibration) */
} pseq_assemble_report_t;


/* Assemble `in_path` into `out_path`, or into `in_path` itself when out_path
 * is NULL. On failure nothing appears at the output path (an input being
 * replaced is untouched) and `message` names the file, and the frame where
 * one is at fault. `report` may be NULL. */
pseq_result_t pseq_assemble(const char *in_path, const char *out_path, const pseq_assemble_options_t *options,
                            pseq_assemble_report_t *report, char message[PSEQ_MESSAGE_SIZE]);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_ASSEMBLE_H */
