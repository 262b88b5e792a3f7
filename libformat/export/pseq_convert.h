/* pseq_convert.h — `pseq convert IN OUT` as one library call of
 * libpseq-export: a new container from an old one, record by record, with
 * angular and spatial resampling, cropping, re-compression and lossy probe
 * storage. Memory stays bounded by a few probes (or volume slices),
 * whatever the length of the file: records are streamed in, and volumes
 * streamed out slice by slice. Calibration, camera, session, tracking and
 * provenance records always come along; a provenance record saying what was
 * done, with which options and version, is appended. */
#ifndef PSEQ_CONVERT_H
#define PSEQ_CONVERT_H

#include <stddef.h>
#include <stdint.h>

#include "pseq_export.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PSEQ_CONVERT_KEEP_CODEC (-1)

typedef struct pseq_convert_options {
    size_t size;             /* sizeof(pseq_convert_options_t) */
    int codec;               /* PSEQ_CONVERT_KEEP_CODEC: records copied as they are stored, rewritten
                                ones keep their record's codec; else PSEQ_CODEC_NONE or _ZSTD for every
                                record (none: mapped access) */
    int zstd_level;          /* 0: 3 when re-compressing, else the writer's default */
    uint32_t probe_pixel;    /* 0: keep; PSEQ_PIXEL_* for probe records (lossy: half, rgb9e5, rgbe);
                                ground-truth probes keep theirs */
    uint32_t volume_pixel;   /* 0: keep; PSEQ_PIXEL_HALF or _FLOAT for volume slices */
    uint32_t mapping;        /* 0: keep; else probes and volumes resampled into it */
    uint32_t width, height;  /* 0: keep; else angular resampling (area-correct) to this size */
    double spacing_m;        /* 0: keep; else volumes resampled along the axis to this spacing */
    int64_t frame_first, frame_last;  /* crop: frames outside are dropped (raw frames, probes, slices, gaps) */
    double z_first_m, z_last_m;       /* crop: probes and slices outside [z_first, z_last] are dropped */
    uint32_t flags;          /* PSEQ_WRITE_OVERWRITE */
    const char *command;     /* the command line, for the provenance record; may be NULL */
    pseq_progress_fn progress;
    void *progress_user;
    /* Volumes stored by a transform codec (volume-coded records, spec/format.md §6.10). */
    int volume_codec;        /* PSEQ_CONVERT_KEEP_CODEC: coded volumes stay coded, plain ones plain;
                                PSEQ_CODEC_NONE: coded volumes decoded into plain ones;
                                PSEQ_VOLUME_CODEC_WAVELET: volumes coded */
    double codec_error;      /* coding: relative RMSE target of each block (0: 0.01, or the
                                input's recorded error when re-coding) */
    double codec_step;       /* coding: a fixed quantization step instead (radiance units) */
    uint32_t codec_block;    /* coding: slices per block (0: 16) */
    double adaptive_error;   /* > 0: drop volume slices that interpolation reproduces within
                                this relative RMSE (volume_adaptive.h) */
    /* Asked with the estimate before the output is opened (the probes and
     * whatever is copied) and again before a volume is resampled or coded
     * (its slices); refusing makes pseq_convert return PSEQ_ERR_LIMIT with
     * the line. May be NULL. */
    pseq_preflight_fn preflight;
    void *preflight_user;
} pseq_convert_options_t;
#define PSEQ_CONVERT_OPTIONS                                                                                    \
    { sizeof(pseq_convert_options_t), PSEQ_CONVERT_KEEP_CODEC, 0, 0, 0, 0, 0, 0, 0, INT64_MIN, INT64_MAX,      \
      -INFINITY, INFINITY, 0, NULL, NULL, NULL, PSEQ_CONVERT_KEEP_CODEC, 0, 0, 0, 0, NULL, NULL }

typedef struct pseq_convert_report {
    uint64_t records_in, records_out;
    uint64_t copied;          /* records copied byte for byte */
    uint64_t rewritten;       /* records decoded and written again */
    uint64_t dropped;         /* records cropped away */
    uint64_t probes_out, slices_in, slices_out;
    uint64_t bytes_in, bytes_out;
    uint64_t pixel_bytes;     /* pixel bytes read (probes and slices), for throughput */
    uint64_t volume_bytes;    /* stored bytes of the volume written (plain or coded) */
    double volume_error;      /* coding or adaptive: the largest relative error measured */
} pseq_convert_report_t;

/* Convert `in` into `out` (which appears only when complete; never the same
 * file as `in`). `message` (512 bytes) names the file and the problem on
 * failure: PSEQ_ERR_NOT_FOUND when the crop leaves no probe or slice of a
 * file that had some, PSEQ_ERR_EXISTS for an existing output,
 * PSEQ_ERR_INVALID_ARGUMENT for unusable options. */
pseq_result_t pseq_convert(const char *in, const char *out, const pseq_convert_options_t *options,
                           pseq_convert_report_t *report, char message[512]);

/* A one-line description of what the options do ("codec=zstd level=19
 * probe-pixel=rgb9e5 ..."), as written to the provenance record. */
void pseq_convert_describe(const pseq_convert_options_t *options, char *out, size_t size);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_CONVERT_H */
