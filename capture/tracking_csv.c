/* tracking_csv.c — the strict tracking CSV parser and writer (tracking_csv.h;
 * format: DESIGN.md "Conventions", README "pseq import"). */
#include "tracking_csv.h"
#include "pseq_output.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "libformat/util/message.h"
#include "libformat/util/vecmath.h"

#define FIELD_MAX 64     /* longest field text: a double needs < 30 */
#define COLUMNS_MAX 10

static const char *const column_names[COLUMNS_MAX] = { "frame", "time", "x",  "y",  "z",
                                                       "qw",    "qx",   "qy", "qz", "quality" };

struct field {
    const char *p;
    size_t n;
};

static int is_blank(char c)
{
    return c == ' ' || c == '\t';
}

/* Split one line (without its end) at commas, trimming blanks; returns the
 * number of fields, or COLUMNS_MAX + 1 when there are more than fit. */
static size_t split(const char *p, size_t n, struct field *f)
{
    size_t count = 0, start = 0;
    for (size_t i = 0; i <= n; i++) {
        if (i < n && p[i] != ',')
            continue;
        if (count == COLUMNS_MAX)
            return COLUMNS_MAX + 1;
        size_t a = start, b = i;
        while (a < b && is_blank(p[a]))
            a++;
        while (b > a && is_blank(p[b - 1]))
            b--;
        f[count].p = p + a;
        f[count].n = b - a;
        count++;
        start = i + 1;
    }
    return count;
}

/* Copy a field into a NUL-terminated buffer; 0 if it is empty, too long or holds a NUL. */
static int field_text(const struct field *f, char buf[FIELD_MAX])
{
    if (f->n == 0 || f->n >= FIELD_MAX || memchr(f->p, 0, f->n))
        return 0;
    memcpy(buf, f->p, f->n);
    buf[f->n] = 0;
    return 1;
}

/* Printable excerpt of a field for messages (garbage may hold control bytes). */
static const char *shown(const struct field *f, char buf[FIELD_MAX])
{
    size_t n = f->n < 24 ? f->n : 24;
    for (size_t i = 0; i < n; i++)
        buf[i] = (f->p[i] >= 32 && f->p[i] < 127) ? f->p[i] : '?';
    if (f->n > n) {
        memcpy(buf + n, "...", 4);
        return buf;
    }
    buf[n] = 0;
    return buf;
}

struct parser {
    const char *name;
    char *message;
    size_t line;
    size_t columns; /* 9 or 10 */
};

static pseq_result_t parse_double(struct parser *ps, const struct field *f, size_t column, double *out)
{
    char buf[FIELD_MAX], show[FIELD_MAX];
    char *end = NULL;
    if (!field_text(f, buf))
        return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s:%zu: column %s: '%s' is not a number", ps->name, ps->line,
                    column_names[column], shown(f, show));
    errno = 0;
    double v = strtod(buf, &end);
    if (end == buf || *end)
        return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s:%zu: column %s: '%s' is not a number", ps->name, ps->line,
                    column_names[column], shown(f, show));
    if (!isfinite(v))
        return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s:%zu: column %s: '%s' is not finite", ps->name, ps->line,
                    column_names[column], buf);
    *out = v;
    return PSEQ_OK;
}

static pseq_result_t parse_header(struct parser *ps, const struct field *f, size_t count)
{
    char show[FIELD_MAX];
    if (count != 9 && count != 10)
        return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT,
                    "%s:%zu: the header must be frame,time,x,y,z,qw,qx,qy,qz[,quality] (found %zu columns)", ps->name,
                    ps->line, count > COLUMNS_MAX ? (size_t)COLUMNS_MAX + 1 : count);
    for (size_t i = 0; i < count; i++)
        if (f[i].n != strlen(column_names[i]) || memcmp(f[i].p, column_names[i], f[i].n) != 0)
            return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s:%zu: header column %zu is '%s', expected '%s'", ps->name,
                        ps->line, i + 1, shown(&f[i], show), column_names[i]);
    ps->columns = count;
    return PSEQ_OK;
}

static pseq_result_t parse_sample(struct parser *ps, const struct field *f, size_t count, double tolerance,
                                  pseq_tracking_sample_t *s)
{
    char buf[FIELD_MAX], show[FIELD_MAX];
    if (count != ps->columns)
        return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s:%zu: %s%zu columns, expected %zu", ps->name, ps->line,
                    count > ps->columns ? "more than " : "", count > ps->columns ? ps->columns : count, ps->columns);
    char *end = NULL;
    if (!field_text(&f[0], buf))
        return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s:%zu: column frame: '%s' is not a whole number", ps->name,
                    ps->line, shown(&f[0], show));
    errno = 0;
    long long frame = strtoll(buf, &end, 10);
    if (end == buf || *end || errno || frame <= INT64_MIN + 1)
        return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s:%zu: column frame: '%s' is not a whole number", ps->name,
                    ps->line, shown(&f[0], show));
    double v[COLUMNS_MAX];
    for (size_t c = 1; c < ps->columns; c++) {
        pseq_result_t rc = parse_double(ps, &f[c], c, &v[c]);
        if (rc)
            return rc;
    }
    if (fabs(v[1]) > 1e9)
        return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s:%zu: time %g s is out of range (at most 1e9 s)", ps->name,
                    ps->line, v[1]);
    double q[4] = { v[5], v[6], v[7], v[8] };
    double norm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(fabs(norm - 1) <= tolerance))
        return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT,
                    "%s:%zu: quaternion (%g, %g, %g, %g) has length %.6g, not 1 (tolerance %g)", ps->name, ps->line,
                    q[0], q[1], q[2], q[3], norm, tolerance);
    double quality = 1.0;
    if (ps->columns == 10) {
        quality = v[9];
        if (quality < 0 || quality > 1)
            return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s:%zu: quality %g is outside 0..1", ps->name, ps->line,
                        quality);
    }
    pseq_quat_normalize(q);
    memset(s, 0, sizeof *s);
    s->frame = frame;
    s->time_us = llround(v[1] * 1e6);
    s->position[0] = v[2];
    s->position[1] = v[3];
    s->position[2] = v[4];
    memcpy(s->orientation, q, sizeof q);
    s->quality = quality;
    return PSEQ_OK;
}

/* Gaps under the default policy (pose.h): an error naming the line after the gap. */
static pseq_result_t check_gaps(struct parser *ps, const pseq_track_t *t, const size_t *lines)
{
    pseq_pose_policy_t policy;
    pseq_result_t rc = pseq_pose_policy_default(t->samples, t->count, &policy);
    if (rc)
        return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, rc, "%s: out of memory checking for gaps", ps->name);
    size_t i;
    if (pseq_pose_find_gap(t->samples, t->count, &policy, 0, &i) != PSEQ_OK)
        return PSEQ_OK;
    const pseq_tracking_sample_t *a = &t->samples[i - 1], *b = &t->samples[i];
    return pseq_say(ps->message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT,
                "%s:%zu: tracking gap: frame %lld at %.6f s follows frame %lld at %.6f s (steps of up to %lld "
                "frame%s and %.6f s are not gaps)",
                ps->name, lines[i], (long long)b->frame, (double)b->time_us * 1e-6, (long long)a->frame,
                (double)a->time_us * 1e-6, (long long)policy.max_frame_step, policy.max_frame_step == 1 ? "" : "s",
                (double)policy.max_step_us * 1e-6);
}

pseq_result_t pseq_tracking_csv_parse(const char *name, const char *text, size_t size,
                                      const pseq_tracking_csv_options_t *options, pseq_track_t *track,
                                      char message[PSEQ_MESSAGE_SIZE])
{
    pseq_tracking_csv_options_t opt = PSEQ_TRACKING_CSV_OPTIONS;
    if (options)
        opt = *options;
    if (opt.unit_tolerance <= 0)
        opt.unit_tolerance = 1e-3;
    if (opt.max_samples == 0)
        opt.max_samples = (size_t)1 << 24;
    if (!name)
        name = "tracking";
    if (!track || (!text && size))
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "%s: no text to parse", name);
    memset(track, 0, sizeof *track);

    struct parser ps = { name, message, 0, 0 };
    size_t cap = 0, *lines = NULL;
    pseq_result_t rc = PSEQ_OK;
    size_t pos = 0;
    /* A UTF-8 byte order mark (spreadsheets write one) is not part of the header. */
    if (size >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0)
        pos = 3;
    while (pos < size && !rc) {
        const char *nl = memchr(text + pos, '\n', size - pos);
        size_t end = nl ? (size_t)(nl - text) : size;
        size_t len = end - pos;
        if (len > 0 && text[pos + len - 1] == '\r')
            len--;
        const char *line = text + pos;
        pos = end + 1;
        ps.line++;
        size_t k = 0;
        while (k < len && is_blank(line[k]))
            k++;
        if (k == len) /* blank lines carry nothing */
            continue;
        struct field f[COLUMNS_MAX];
        size_t count = split(line, len, f);
        if (ps.columns == 0) {
            rc = parse_header(&ps, f, count);
            continue;
        }
        if (track->count == cap) {
            if (cap >= opt.max_samples) {
                rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_LIMIT, "%s:%zu: more than %zu samples", name, ps.line, opt.max_samples);
                break;
            }
            size_t grown = cap ? cap * 2 : 256;
            if (grown > opt.max_samples)
                grown = opt.max_samples;
            pseq_tracking_sample_t *s = realloc(track->samples, grown * sizeof *s);
            if (s)
                track->samples = s;
            size_t *l = realloc(lines, grown * sizeof *l);
            if (l)
                lines = l;
            if (!s || !l) {
                rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_OUT_OF_MEMORY, "%s:%zu: out of memory", name, ps.line);
                break;
            }
            cap = grown;
        }
        pseq_tracking_sample_t *s = &track->samples[track->count];
        if ((rc = parse_sample(&ps, f, count, opt.unit_tolerance, s)))
            break;
        if (track->count > 0) {
            const pseq_tracking_sample_t *prev = s - 1;
            if (s->frame <= prev->frame)
                rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s:%zu: frame %lld does not follow frame %lld (line %zu)", name,
                          ps.line, (long long)s->frame, (long long)prev->frame, lines[track->count - 1]);
            else if (s->time_us <= prev->time_us)
                rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT,
                          "%s:%zu: time %.6f s of frame %lld is not after %.6f s (line %zu): time must increase", name,
                          ps.line, (double)s->time_us * 1e-6, (long long)s->frame, (double)prev->time_us * 1e-6,
                          lines[track->count - 1]);
            /* Poses between samples are interpolated linearly (pose.h): the
             * step to the next sample must itself be a finite number. */
            for (int axis = 0; axis < 3 && !rc; axis++)
                if (!isfinite(s->position[axis] - prev->position[axis]))
                    rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT,
                              "%s:%zu: column %c: %g is too far from %g (line %zu) to interpolate between them", name,
                              ps.line, "xyz"[axis], s->position[axis], prev->position[axis], lines[track->count - 1]);
            if (rc)
                break;
        }
        lines[track->count++] = ps.line;
    }
    if (!rc && ps.columns == 0)
        rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s:%zu: no header line (frame,time,x,y,z,qw,qx,qy,qz)", name,
                  ps.line ? ps.line : 1);
    else if (!rc && track->count == 0)
        rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s:%zu: no samples after the header", name, ps.line);
    if (!rc && !opt.allow_gaps)
        rc = check_gaps(&ps, track, lines);
    free(lines);
    if (rc)
        pseq_track_free(track);
    return rc;
}

pseq_result_t pseq_tracking_csv_read(const char *path, const pseq_tracking_csv_options_t *options,
                                     pseq_track_t *track, char message[PSEQ_MESSAGE_SIZE])
{
    size_t max_bytes = options && options->max_bytes ? options->max_bytes : (size_t)2 << 30;
    if (!path || !track)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "no tracking file given");
    memset(track, 0, sizeof *track);
    FILE *f = fopen(path, "rb");
    if (!f)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_IO, "%s: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        fclose(f);
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_IO, "%s: not a regular file", path);
    }
    if ((uint64_t)st.st_size > max_bytes) {
        fclose(f);
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_LIMIT, "%s: %lld bytes, more than the limit of %zu", path,
                    (long long)st.st_size, max_bytes);
    }
    size_t n = (size_t)st.st_size;
    char *text = malloc(n ? n : 1);
    if (!text) {
        fclose(f);
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory", path);
    }
    size_t got = fread(text, 1, n, f);
    int bad = ferror(f);
    fclose(f);
    if (bad || got != n) {
        free(text);
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_IO, "%s: read failed", path);
    }
    pseq_result_t rc = pseq_tracking_csv_parse(path, text, n, options, track, message);
    free(text);
    return rc;
}

pseq_result_t pseq_tracking_csv_write(const char *path, const pseq_tracking_sample_t *s, size_t n,
                                      char message[PSEQ_MESSAGE_SIZE])
{
    if (!path || (!s && n))
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "nothing to write");
    pseq_output_t o;
    pseq_result_t rc = pseq_output_begin(&o, path, 1, 0, message);
    if (rc || (rc = pseq_output_open(&o, message)))
        return rc;
    pseq_output_printf(&o, "frame,time,x,y,z,qw,qx,qy,qz,quality\n");
    for (size_t i = 0; i < n && !o.error; i++) {
        long long frame = s[i].frame == PSEQ_NO_FRAME ? (long long)i : (long long)s[i].frame;
        /* %.17g: doubles come back bit for bit; time is whole microseconds. */
        pseq_output_printf(&o, "%lld,%.6f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", frame,
                           (double)s[i].time_us * 1e-6, s[i].position[0], s[i].position[1], s[i].position[2],
                           s[i].orientation[0], s[i].orientation[1], s[i].orientation[2], s[i].orientation[3],
                           s[i].quality);
    }
    return pseq_output_commit(&o, 1, message);
}
