/* range.c — ranges and sizes of command-line options (range.h). */
#include "range.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

/* Split "A:B" into its ends; an end left out is NULL. */
static int split(const char *text, char *a, char *b, size_t n)
{
    const char *colon = strchr(text, ':');
    size_t la = colon ? (size_t)(colon - text) : strlen(text);
    if (la >= n || (colon && strlen(colon + 1) >= n))
        return -1;
    memcpy(a, text, la);
    a[la] = 0;
    if (colon)
        strcpy(b, colon + 1);
    else
        strcpy(b, a);
    return 0;
}

int range_parse_frames(const char *text, const char *option, int64_t *first, int64_t *last)
{
    char a[64], b[64];
    long long lo = INT64_MIN, hi = INT64_MAX;
    if (split(text, a, b, sizeof a) != 0 || (!*a && !*b)) {
        cli_error("%s: '%s' is not a range of frames (A:B, A:, :B or A)", option, text);
        return -1;
    }
    if ((*a && cli_parse_int(a, option, INT64_MIN + 2, INT64_MAX, &lo)) ||
        (*b && cli_parse_int(b, option, INT64_MIN + 2, INT64_MAX, &hi)))
        return -1;
    if (lo > hi) {
        cli_error("%s: the range %s is empty", option, text);
        return -1;
    }
    *first = lo;
    *last = hi;
    return 0;
}

int range_parse_metres(const char *text, const char *option, double *first, double *last)
{
    char a[64], b[64];
    double lo = -INFINITY, hi = INFINITY;
    if (split(text, a, b, sizeof a) != 0 || (!*a && !*b)) {
        cli_error("%s: '%s' is not a range of metres (A:B, A:, :B or A)", option, text);
        return -1;
    }
    if ((*a && cli_parse_double(a, option, -1e12, 1e12, &lo)) || (*b && cli_parse_double(b, option, -1e12, 1e12, &hi)))
        return -1;
    if (lo > hi) {
        cli_error("%s: the range %s is empty", option, text);
        return -1;
    }
    *first = lo;
    *last = hi;
    return 0;
}

int size_parse(const char *text, const char *option, uint32_t *width, uint32_t *height)
{
    char w[32], h[32];
    const char *x = strchr(text, 'x');
    long long wv, hv;
    if (!x || (size_t)(x - text) >= sizeof w || strlen(x + 1) >= sizeof h) {
        cli_error("%s: '%s' is not a size WxH", option, text);
        return -1;
    }
    memcpy(w, text, (size_t)(x - text));
    w[x - text] = 0;
    strcpy(h, x + 1);
    if (cli_parse_int(w, option, 1, 32768, &wv) || cli_parse_int(h, option, 1, 32768, &hv))
        return -1;
    *width = (uint32_t)wv;
    *height = (uint32_t)hv;
    return 0;
}
