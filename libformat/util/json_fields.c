/* json_fields.c — strict JSON field readers (see json_fields.h). */
#include "json_fields.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int jf_fail(json_fields_t *jf, const char *fmt, ...)
{
    char text[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    snprintf(jf->message, 512, "%s: %s", jf->file, text);
    return -1;
}

char *jf_slurp(json_fields_t *jf, const char *path, size_t max_bytes)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(jf->message, 512, "%s: %s", path, strerror(errno));
        return NULL;
    }
    char *buf = NULL;
    size_t n = 0, cap = 0;
    for (;;) {
        if (n + 4096 + 1 > cap) {
            cap = cap ? 2 * cap : 8192;
            char *nb = realloc(buf, cap);
            if (!nb) {
                free(buf);
                fclose(f);
                snprintf(jf->message, 512, "%s: out of memory", path);
                return NULL;
            }
            buf = nb;
        }
        size_t got = fread(buf + n, 1, 4096, f);
        n += got;
        if (n > max_bytes) {
            free(buf);
            fclose(f);
            snprintf(jf->message, 512, "%s: larger than %zu bytes", path, max_bytes);
            return NULL;
        }
        if (got < 4096)
            break;
    }
    int err = ferror(f);
    fclose(f);
    if (err) {
        free(buf);
        snprintf(jf->message, 512, "%s: read error", path);
        return NULL;
    }
    buf[n] = 0;
    return buf;
}

json_t *jf_parse(json_fields_t *jf, const char *text)
{
    json_error_t e;
    json_t *root = json_loads(text, JSON_REJECT_DUPLICATES, &e);
    if (!root) {
        jf_fail(jf, "line %d column %d: %s", e.line, e.column, e.text);
        return NULL;
    }
    if (!json_is_object(root)) {
        json_decref(root);
        jf_fail(jf, "not a JSON object");
        return NULL;
    }
    return root;
}

int jf_keys(json_fields_t *jf, const json_t *obj, const char *where, const char *const *allowed)
{
    if (!json_is_object(obj))
        return jf_fail(jf, "%s: expected an object", where);
    const char *key;
    json_t *value;
    json_object_foreach((json_t *)obj, key, value) {
        (void)value;
        int known = 0;
        for (const char *const *a = allowed; *a; a++)
            if (strcmp(*a, key) == 0)
                known = 1;
        if (!known)
            return jf_fail(jf, "%s%s%s: unknown key", where, *where ? "." : "", key);
    }
    return 0;
}

static const json_t *field(json_fields_t *jf, const json_t *obj, const char *where, const char *key, int required,
                           int *rc)
{
    const json_t *v = json_object_get(obj, key);
    *rc = 0;
    if (!v && required)
        *rc = jf_fail(jf, "%s%s%s: missing", where, *where ? "." : "", key);
    return v;
}

int jf_number(json_fields_t *jf, const json_t *obj, const char *where, const char *key, int required, double min,
              double max, double *out)
{
    int rc;
    const json_t *v = field(jf, obj, where, key, required, &rc);
    if (!v)
        return rc;
    double x = json_number_value(v);
    if (!json_is_number(v) || !isfinite(x) || x < min || x > max)
        return jf_fail(jf, "%s%s%s: expected a number from %g to %g", where, *where ? "." : "", key, min, max);
    *out = x;
    return 0;
}

int jf_integer(json_fields_t *jf, const json_t *obj, const char *where, const char *key, int required,
               long long min, long long max, long long *out)
{
    int rc;
    const json_t *v = field(jf, obj, where, key, required, &rc);
    if (!v)
        return rc;
    if (!json_is_integer(v) || json_integer_value(v) < min || json_integer_value(v) > max)
        return jf_fail(jf, "%s%s%s: expected a whole number from %lld to %lld", where, *where ? "." : "", key, min,
                       max);
    *out = json_integer_value(v);
    return 0;
}

int jf_bool(json_fields_t *jf, const json_t *obj, const char *where, const char *key, int *out)
{
    int rc;
    const json_t *v = field(jf, obj, where, key, 0, &rc);
    if (!v)
        return rc;
    if (!json_is_boolean(v))
        return jf_fail(jf, "%s%s%s: expected true or false", where, *where ? "." : "", key);
    *out = json_is_true(v);
    return 0;
}

int jf_string(json_fields_t *jf, const json_t *obj, const char *where, const char *key, int required,
              const char **out)
{
    int rc;
    const json_t *v = field(jf, obj, where, key, required, &rc);
    if (!v)
        return rc;
    if (!json_is_string(v))
        return jf_fail(jf, "%s%s%s: expected a string", where, *where ? "." : "", key);
    *out = json_string_value(v);
    return 0;
}

int jf_numbers(json_fields_t *jf, const json_t *obj, const char *where, const char *key, int required, size_t n,
               double min, double max, double *out)
{
    int rc;
    const json_t *v = field(jf, obj, where, key, required, &rc);
    if (!v)
        return rc;
    if (!json_is_array(v) || json_array_size(v) != n)
        return jf_fail(jf, "%s%s%s: expected an array of %zu numbers", where, *where ? "." : "", key, n);
    for (size_t i = 0; i < n; i++) {
        const json_t *e = json_array_get(v, i);
        double x = json_number_value(e);
        if (!json_is_number(e) || !isfinite(x) || x < min || x > max)
            return jf_fail(jf, "%s%s%s[%zu]: expected a number from %g to %g", where, *where ? "." : "", key, i,
                           min, max);
    }
    for (size_t i = 0; i < n; i++)
        out[i] = json_number_value(json_array_get(v, i));
    return 0;
}
