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

/* Both ends of "A:B" through `end`, each bounded by [lo, hi] of its kind. */
static int parse_range(const char *text, const char *option, const char *what,
                       int (*end)(const char *text, const char *option, void *out), void *first, void *last,
                       int (*less)(const void *a, const void *b))
{
    char a[64], b[64];
    if (split(text, a, b, sizeof a) != 0 || (!*a && !*b)) {
        cli_error("%s: '%s' is not a range of %s (A:B, A:, :B or A)", option, text, what);
        return -1;
    }
    if ((*a && end(a, option, first)) || (*b && end(b, option, last)))
        return -1;
    if (less(last, first)) {
        cli_error("%s: the range %s is empty", option, text);
        return -1;
    }
    return 0;
}

static int frame_end(const char *text, const char *option, void *out)
{
    long long v;
    if (cli_parse_int(text, option, INT64_MIN + 2, INT64_MAX, &v))
        return -1;
    *(int64_t *)out = v;
    return 0;
}

static int frame_less(const void *a, const void *b)
{
    return *(const int64_t *)a < *(const int64_t *)b;
}

static int metre_end(const char *text, const char *option, void *out)
{
    return cli_parse_double(text, option, -1e12, 1e12, out);
}

static int metre_less(const void *a, const void *b)
{
    return *(const double *)a < *(const double *)b;
}

int range_parse_frames(const char *text, const char *option, int64_t *first, int64_t *last)
{
    int64_t lo = INT64_MIN, hi = INT64_MAX;
    if (parse_range(text, option, "frames", frame_end, &lo, &hi, frame_less))
        return -1;
    *first = lo;
    *last = hi;
    return 0;
}

int range_parse_frame_set(const char *text, const char *option, int64_t (*ranges)[2], size_t max, size_t *count)
{
    char item[160];
    *count = 0;
    for (const char *at = text;;) {
        const char *comma = strchr(at, ',');
        size_t len = comma ? (size_t)(comma - at) : strlen(at);
        if (len >= sizeof item) {
            cli_error("%s: '%.*s' is too long for a range", option, (int)len, at);
            return -1;
        }
        if (*count == max) {
            cli_error("%s: more than %zu ranges", option, max);
            return -1;
        }
        memcpy(item, at, len);
        item[len] = 0;
        ranges[*count][0] = INT64_MIN;
        ranges[*count][1] = INT64_MAX;
        if (range_parse_frames(item, option, &ranges[*count][0], &ranges[*count][1]))
            return -1;
        ++*count;
        if (!comma)
            return 0;
        at = comma + 1;
    }
}

int range_parse_metres(const char *text, const char *option, double *first, double *last)
{
    double lo = -INFINITY, hi = INFINITY;
    if (parse_range(text, option, "metres", metre_end, &lo, &hi, metre_less))
        return -1;
    *first = lo;
    *last = hi;
    return 0;
}

int open_input(const char *path, uint32_t flags, pseq_reader_t **r)
{
    pseq_result_t rc = pseq_reader_open(r, path, NULL, flags);
    if (!rc)
        return CLI_OK;
    int status = cli_fail(path, rc, pseq_reader_message(*r));
    pseq_reader_close(r);
    return status;
}
