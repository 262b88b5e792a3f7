/* convert_internal.h — what the files of pseq_convert share (convert.c:
 * the record loop and provenance; convert_probe.c: probe records;
 * convert_volume.c: volumes). Not installed. */
#ifndef PSEQ_CONVERT_INTERNAL_H
#define PSEQ_CONVERT_INTERNAL_H

#include <stdarg.h>

#include "pseq_convert.h"

typedef struct conv {
    pseq_reader_t *r;
    pseq_writer_t *w;
    const pseq_convert_options_t *o;
    pseq_convert_report_t rep;
    char *message;      /* 512 bytes */
    const char *in_path, *out_path;
    uint64_t progress_done, progress_total; /* records, for long steps inside one */
} conv_t;

/* Set the message (prefixed by nothing: callers name the file) and return code. */
pseq_result_t conv_fail(conv_t *c, pseq_result_t code, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* Ask the caller's pre-flight check (options.preflight) about an estimate
 * of what comes next; PSEQ_OK, or PSEQ_ERR_LIMIT with its line as the message. */
pseq_result_t conv_preflight(conv_t *c, double memory_bytes, double output_bytes);

/* The codec a rewritten record gets: the option's, or (keep) the record's own. */
int conv_codec_for(const conv_t *c, size_t record);

/* A growable scratch buffer. */
typedef struct scratch {
    void *data;
    size_t size;
} scratch_t;
/* Make room for `bytes`; PSEQ_ERR_OUT_OF_MEMORY. */
pseq_result_t scratch_reserve(scratch_t *s, size_t bytes);
void scratch_free(scratch_t *s);

/* Copy record i into the output: verbatim, or decoded and stored again with
 * the option's codec and level. */
pseq_result_t conv_copy_record(conv_t *c, size_t i);

/* Probe record i: cropped, copied or rewritten. */
pseq_result_t conv_probe(conv_t *c, size_t i);

/* Volume record i: cropped, resampled, re-encoded, streamed out. */
pseq_result_t conv_volume(conv_t *c, size_t i);

/* Whether the options change a probe's geometry (mapping or size). */
int conv_changes_geometry(const pseq_convert_options_t *o, uint32_t mapping, uint32_t width, uint32_t height);
/* The geometry probes and slices get: mapping, width, height. */
void conv_geometry(const pseq_convert_options_t *o, uint32_t mapping, uint32_t width, uint32_t height, uint32_t *m,
                   uint32_t *w, uint32_t *h);

#endif /* PSEQ_CONVERT_INTERNAL_H */
