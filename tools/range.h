/* range.h — what the option parsers of `pseq export` and `pseq convert`
 * share: closed ranges "A:B" (either end may be left out: "A:", ":B"; "A"
 * alone is A:A) of frames or of metres along the axis, and opening the
 * input. The parsers return 0, or -1 after a one-line error naming the
 * option. */
#ifndef PSEQ_RANGE_H
#define PSEQ_RANGE_H

#include <stdint.h>

#include "pseq.h"

int range_parse_frames(const char *text, const char *option, int64_t *first, int64_t *last);
/* A set of frames: ranges as above joined by commas ("3,7,10:12"), at most
 * `max` of them, into ranges[*count]. */
int range_parse_frame_set(const char *text, const char *option, int64_t (*ranges)[2], size_t max, size_t *count);
int range_parse_metres(const char *text, const char *option, double *first, double *last);

/* Open `path` for reading (flags as pseq_reader_open). Returns CLI_OK with
 * *r set, or CLI_FAILED after the one-line error. */
int open_input(const char *path, uint32_t flags, pseq_reader_t **r);

#endif /* PSEQ_RANGE_H */
