/* range.h — the option values that `pseq export` and `pseq convert` share:
 * closed ranges "A:B" (either end may be left out: "A:", ":B"; "A" alone is
 * A:A) of frames or of metres along the axis, and image sizes "WxH". Each
 * returns 0, or -1 after a one-line error naming the option. */
#ifndef PSEQ_RANGE_H
#define PSEQ_RANGE_H

#include <stdint.h>

int range_parse_frames(const char *text, const char *option, int64_t *first, int64_t *last);
int range_parse_metres(const char *text, const char *option, double *first, double *last);
int size_parse(const char *text, const char *option, uint32_t *width, uint32_t *height);

#endif /* PSEQ_RANGE_H */
