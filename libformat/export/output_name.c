/* output_name.c — numbered output names: one frame-number slot in a
 * pattern, as printf's %04d or oiiotool's #### (pseq_export.h). */
#include <ctype.h>
#include <stdio.h>
#include <string.h>

#include "pseq_export.h"

/* A slot found in a pattern: where it is and how wide. */
struct slot {
    size_t at, len;   /* bytes of the pattern it replaces */
    int width, zero;  /* printf width and '0' flag */
};

/* Returns the number of slots (0, 1) or -1; fills *s for the first. */
static int find_slots(const char *p, struct slot *s)
{
    int found = 0;
    for (size_t i = 0; p[i];) {
        if (p[i] == '%') {
            if (p[i + 1] == '%') {
                i += 2;
                continue;
            }
            size_t j = i + 1;
            int zero = 0, width = 0;
            if (p[j] == '0') {
                zero = 1;
                j++;
            }
            while (isdigit((unsigned char)p[j]) && width < 100)
                width = width * 10 + (p[j++] - '0');
            if (p[j] != 'd' || width >= 100 || found++)
                return -1;
            *s = (struct slot){ i, j + 1 - i, width, zero };
            i = j + 1;
        } else if (p[i] == '#') {
            size_t j = i;
            while (p[j] == '#')
                j++;
            if (found++ || j - i >= 100)
                return -1;
            *s = (struct slot){ i, j - i, (int)(j - i), 1 };
            i = j;
        } else {
            i++;
        }
    }
    return found;
}

int pseq_output_pattern_slots(const char *pattern)
{
    struct slot s;
    return pattern ? find_slots(pattern, &s) : -1;
}

pseq_result_t pseq_output_name(const char *pattern, int64_t frame, char *out, size_t size)
{
    struct slot s;
    if (!pattern || !out || find_slots(pattern, &s) != 1)
        return PSEQ_ERR_INVALID_ARGUMENT;
    char number[128];
    snprintf(number, sizeof number, s.zero ? "%0*lld" : "%*lld", s.width, (long long)frame);
    size_t o = 0;
    for (size_t i = 0; pattern[i];) {
        const char *piece = pattern + i;
        size_t n = 1;
        if (i == s.at) {
            piece = number;
            n = strlen(number);
            i += s.len;
        } else if (pattern[i] == '%' && pattern[i + 1] == '%') {
            i += 2;
        } else {
            i++;
        }
        if (o + n >= size)
            return PSEQ_ERR_BUFFER_TOO_SMALL;
        memcpy(out + o, piece, n);
        o += n;
    }
    out[o] = 0;
    return PSEQ_OK;
}
