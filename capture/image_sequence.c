/* image_sequence.c — printf and glob patterns to a list of image files
 * (image_sequence.h). */
#include "image_sequence.h"

#include <glob.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "libformat/util/message.h"

#define FIRST_SEARCH 100000

/* One %[flags][width]d and otherwise only %%: 1; no conversion: 0; else -1. */
static int printf_conversions(const char *p)
{
    int n = 0;
    for (; *p; p++) {
        if (*p != '%')
            continue;
        if (p[1] == '%') {
            p++;
            continue;
        }
        p++;
        while (*p == '0' || *p == '-' || *p == '+' || *p == ' ')
            p++;
        while (*p >= '0' && *p <= '9')
            p++;
        if (*p != 'd')
            return -1;
        n++;
    }
    return n <= 1 ? n : -1;
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static pseq_result_t push(pseq_image_sequence_t *seq, size_t *cap, const char *path, int64_t frame, char *message)
{
    if (seq->count == *cap) {
        size_t grown = *cap ? *cap * 2 : 64;
        pseq_image_file_t *f = realloc(seq->files, grown * sizeof *f);
        if (!f)
            return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_OUT_OF_MEMORY, "out of memory listing images");
        seq->files = f;
        *cap = grown;
    }
    char *copy = strdup(path);
    if (!copy)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_OUT_OF_MEMORY, "out of memory listing images");
    seq->files[seq->count].path = copy;
    seq->files[seq->count].frame = frame;
    seq->count++;
    return PSEQ_OK;
}

static pseq_result_t expand_printf(const char *pattern, int64_t first, size_t max_files,
                                   pseq_image_sequence_t *seq, char message[512])
{
    char path[4096];
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
    if (first < 0) { /* the lowest number that exists, looking as far as FIRST_SEARCH */
        for (first = 0; first < FIRST_SEARCH; first++) {
            snprintf(path, sizeof path, pattern, (int)first);
            if (exists(path))
                break;
        }
        if (first == FIRST_SEARCH)
            return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "%s: no image numbered 0 to %d", pattern, FIRST_SEARCH - 1);
    }
    size_t cap = 0;
    for (int64_t f = first; f <= INT32_MAX; f++) {
        if ((size_t)snprintf(path, sizeof path, pattern, (int)f) >= sizeof path)
            return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "%s: the pattern gives too long a name", pattern);
#pragma GCC diagnostic pop
        if (!exists(path))
            break;
        if (seq->count == max_files)
            return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_LIMIT, "%s: more than %zu images", pattern, max_files);
        pseq_result_t rc = push(seq, &cap, path, f, message);
        if (rc)
            return rc;
    }
    if (seq->count == 0)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "%s: no image %s (the sequence starts at frame %lld)", pattern,
                   path, (long long)first);
    return PSEQ_OK;
}

pseq_result_t pseq_image_sequence_expand(const char *pattern, int64_t first_frame, size_t max_files,
                                         pseq_image_sequence_t *seq, char message[512])
{
    if (!pattern || !*pattern || !seq)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "no image pattern");
    memset(seq, 0, sizeof *seq);
    pseq_result_t rc;
    int conv = printf_conversions(pattern);
    if (conv < 0) {
        rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT,
                 "%s: a sequence pattern takes one %%d conversion (e.g. %%04d), and %%%% for a percent sign",
                 pattern);
    } else if (conv == 1) {
        rc = expand_printf(pattern, first_frame, max_files, seq, message);
    } else if (strpbrk(pattern, "*?[")) {
        glob_t g;
        int grc = glob(pattern, 0, NULL, &g); /* sorted by name */
        size_t cap = 0;
        int64_t base = first_frame < 0 ? 0 : first_frame;
        rc = PSEQ_OK;
        if (grc == GLOB_NOMATCH)
            rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "%s: no file matches", pattern);
        else if (grc != 0)
            rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_IO, "%s: cannot list the files", pattern);
        else if (g.gl_pathc > max_files)
            rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_LIMIT, "%s: more than %zu images", pattern, max_files);
        for (size_t i = 0; !rc && i < g.gl_pathc; i++)
            rc = push(seq, &cap, g.gl_pathv[i], base + (int64_t)i, message);
        if (grc == 0)
            globfree(&g);
    } else if (!exists(pattern)) {
        rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "%s: no such file", pattern);
    } else {
        size_t cap = 0;
        rc = push(seq, &cap, pattern, first_frame < 0 ? 0 : first_frame, message);
    }
    if (rc)
        pseq_image_sequence_free(seq);
    return rc;
}

void pseq_image_sequence_free(pseq_image_sequence_t *seq)
{
    if (!seq)
        return;
    for (size_t i = 0; i < seq->count; i++)
        free(seq->files[i].path);
    free(seq->files);
    memset(seq, 0, sizeof *seq);
}
