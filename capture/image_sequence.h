/* image_sequence.h — the files of an image sequence named by one pattern:
 * printf-style ("probe_%04d.exr": the number is the frame number, counted up
 * from the first that exists until the first missing one) or glob
 * (shots/STAR.hdr with a real star: sorted by name, numbered from `first_frame`). */
#ifndef PSEQ_IMAGE_SEQUENCE_H
#define PSEQ_IMAGE_SEQUENCE_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct pseq_image_file {
    char *path;    /* malloc'd */
    int64_t frame; /* frame number */
} pseq_image_file_t;

typedef struct pseq_image_sequence {
    size_t count;
    pseq_image_file_t *files; /* in frame order; free with pseq_image_sequence_free */
} pseq_image_sequence_t;

/* Expand `pattern`. A printf pattern holds exactly one %d conversion (flags
 * and width allowed, e.g. %04d, no other % but %%); it starts at
 * `first_frame` (if -1: the lowest of 0..99999 that exists) and stops at the
 * first missing number, at most `max_files`. A pattern with * ? or [ is a
 * glob. Anything else is one file. PSEQ_ERR_NOT_FOUND (message says what was
 * looked for) when nothing matches; PSEQ_ERR_INVALID_ARGUMENT for a bad
 * pattern; PSEQ_ERR_LIMIT beyond max_files. */
pseq_result_t pseq_image_sequence_expand(const char *pattern, int64_t first_frame, size_t max_files,
                                         pseq_image_sequence_t *seq, char message[512]);

void pseq_image_sequence_free(pseq_image_sequence_t *seq);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_IMAGE_SEQUENCE_H */
