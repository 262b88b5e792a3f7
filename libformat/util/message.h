/* message.h — the one error helper of every library: a failure is a
 * pseq_result_t returned and one line put into the caller's buffer
 * (PSEQ_MESSAGE_SIZE bytes, pseq.h), cut to fit rather than overflowing.
 * Header-only, so that libpseq uses it without linking libpseq-util. */
#ifndef PSEQ_UTIL_MESSAGE_H
#define PSEQ_UTIL_MESSAGE_H

#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include "pseq.h"

static inline pseq_result_t pseq_vsay(char *message, size_t size, pseq_result_t code, const char *fmt, va_list ap)
    __attribute__((format(printf, 4, 0)));
static inline pseq_result_t pseq_vsay(char *message, size_t size, pseq_result_t code, const char *fmt, va_list ap)
{
    if (message && size)
        (void)!vsnprintf(message, size, fmt, ap);
    return code;
}

/* Format into message[size] (nothing if message is NULL); returns code. */
static inline pseq_result_t pseq_say(char *message, size_t size, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static inline pseq_result_t pseq_say(char *message, size_t size, pseq_result_t code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    pseq_vsay(message, size, code, fmt, ap);
    va_end(ap);
    return code;
}

#endif /* PSEQ_UTIL_MESSAGE_H */
