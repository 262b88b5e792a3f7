/* capture_message.h — the one helper capture/ modules use to put a formatted
 * message into a caller's buffer and return a result code, so error paths
 * stay one line. Not installed. */
#ifndef PSEQ_CAPTURE_MESSAGE_H
#define PSEQ_CAPTURE_MESSAGE_H

#include <stddef.h>

#include "pseq.h"

/* Format into message[size] (if message is not NULL); returns code. */
pseq_result_t capture_say(char *message, size_t size, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

#endif /* PSEQ_CAPTURE_MESSAGE_H */
