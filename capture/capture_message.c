/* capture_message.c — see capture_message.h. */
#include "capture_message.h"

#include <stdarg.h>
#include <stdio.h>

pseq_result_t capture_say(char *message, size_t size, pseq_result_t code, const char *fmt, ...)
{
    if (message && size) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(message, size, fmt, ap);
        va_end(ap);
    }
    return code;
}
