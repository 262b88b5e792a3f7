/* json_fields.h — strict reading of JSON configuration files (jansson):
 * every key must be known, every value checked, and the first problem
 * becomes one message "FILE: where.key: problem". Shared by the scene
 * loader (spec/sim-scene.md) and the rig configuration (spec/rig.md). */
#ifndef PSEQ_JSON_FIELDS_H
#define PSEQ_JSON_FIELDS_H

#include <jansson.h>
#include <stdint.h>

typedef struct json_fields {
    const char *file; /* named in messages */
    char *message;    /* 512 bytes, caller's */
} json_fields_t;

/* Record a problem (printf-style, after "FILE: "); returns -1. */
int jf_fail(json_fields_t *jf, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Parse `text` as one JSON object (duplicates rejected); NULL after jf_fail. */
json_t *jf_parse(json_fields_t *jf, const char *text);
/* Read a whole file (at most max_bytes) into a malloc'd NUL-terminated
 * string; NULL after jf_fail naming the file and errno. */
char *jf_slurp(json_fields_t *jf, const char *path, size_t max_bytes);

/* `obj` must be an object whose keys are all in the NULL-terminated list. */
int jf_keys(json_fields_t *jf, const json_t *obj, const char *where, const char *const *allowed);

/* Each reader: when the key is absent, returns 0 and leaves *out as it is
 * unless `required` (then fails); otherwise checks type and range. */
int jf_number(json_fields_t *jf, const json_t *obj, const char *where, const char *key, int required, double min,
              double max, double *out);
int jf_integer(json_fields_t *jf, const json_t *obj, const char *where, const char *key, int required,
               long long min, long long max, long long *out);
int jf_bool(json_fields_t *jf, const json_t *obj, const char *where, const char *key, int *out);
/* A string, borrowed from `obj`. */
int jf_string(json_fields_t *jf, const json_t *obj, const char *where, const char *key, int required,
              const char **out);
/* An array of exactly n numbers, each in [min, max]. */
int jf_numbers(json_fields_t *jf, const json_t *obj, const char *where, const char *key, int required, size_t n,
               double min, double max, double *out);

#endif /* PSEQ_JSON_FIELDS_H */
