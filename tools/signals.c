/* signals.c — the pseq tool's signal handler (signals.h). It removes every
 * temporary the libraries registered (pseq_temp.h: unlinked in the handler
 * itself, because the work runs in library loops and worker threads that
 * never look at a flag; temp_registry.c says why that is safe) and ends
 * the process at once with _exit(128 + signal), the status a shell reports
 * for a command killed by that signal. Everything here is
 * async-signal-safe: the note is formatted before any signal can come. */
#include "signals.h"

#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "pseq_temp.h"

static const int handled[] = { SIGINT, SIGTERM, SIGHUP };
static const char *const names[] = { "SIGINT", "SIGTERM", "SIGHUP" };
#define HANDLED (sizeof handled / sizeof handled[0])
static char note[HANDLED][128];
static size_t note_len[HANDLED];

static void on_signal(int sig)
{
    pseq_temp_remove_all();
    for (size_t k = 0; k < HANDLED; k++)
        if (handled[k] == sig && write(STDERR_FILENO, note[k], note_len[k]) < 0)
            break; /* nothing more to do about it: the process ends */
    _exit(128 + sig);
}

void signals_install(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    for (size_t k = 0; k < HANDLED; k++)
        sigaddset(&sa.sa_mask, handled[k]); /* one handler at a time */
    for (size_t k = 0; k < HANDLED; k++) {
        int n = snprintf(note[k], sizeof note[k], "pseq %s: stopped by %s; its temporary files are removed\n",
                         cli_command, names[k]);
        note_len[k] = n > 0 && (size_t)n < sizeof note[k] ? (size_t)n : 0;
        struct sigaction old;
        if (sigaction(handled[k], NULL, &old) == 0 && old.sa_handler != SIG_IGN)
            sigaction(handled[k], &sa, NULL);
    }
}
