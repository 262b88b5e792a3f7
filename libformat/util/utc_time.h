/* utc_time.h — the one form of the times probeseq writes (provenance
 * "time", session metadata, archive catalogs): ISO 8601 in UTC to the
 * second, "2026-12-25T06:57:13Z" (spec/format.md §6.1). Header-only, so
 * libpseq's own writers use it without linking libpseq-util. */
#ifndef PSEQ_UTIL_UTC_TIME_H
#define PSEQ_UTIL_UTC_TIME_H

#include <time.h>

#define PSEQ_UTC_SIZE 32 /* bytes a formatted time needs, with its NUL */

static inline void pseq_utc_format(time_t t, char out[PSEQ_UTC_SIZE])
{
    struct tm tm;
    if (!gmtime_r(&t, &tm) || !strftime(out, PSEQ_UTC_SIZE, "%Y-%m-%dT%H:%M:%SZ", &tm))
        out[0] = 0; /* a time gmtime cannot represent: written as empty, never garbage */
}

static inline void pseq_utc_now(char out[PSEQ_UTC_SIZE])
{
    pseq_utc_format(time(NULL), out);
}

#endif
