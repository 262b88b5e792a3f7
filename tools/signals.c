/* signals.c — the pseq tool's signal handler (signals.h). It removes every
 * temporary the libraries registered (pseq_temp.h: unlinked in the handler
 * itself, because the work runs in library loops and worker threads that
 * never look at a flag; temp_registry.c says why that is safe) and ends
 * the process at once with _exit(128 + signal), the status a shell reports
 * for a command killed by that signal. Everything here is
 * async-signal-safe: write, strlen, unlink, rmdir, _exit. */
#include "signals.h"

#include <pthread.h>
#include <signal.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "pseq_temp.h"

static const int handled[] = { SIGINT, SIGTERM, SIGHUP };
static const char *const tails[] = { ": stopped by SIGINT; its temporary files are removed\n",
                                     ": stopped by SIGTERM; its temporary files are removed\n",
                                     ": stopped by SIGHUP; its temporary files are removed\n" };
#define HANDLED (sizeof handled / sizeof handled[0])

static void say(const char *s)
{
    if (write(STDERR_FILENO, s, strlen(s)) < 0)
        return; /* nothing more to do about it: the process ends */
}

static void on_signal(int sig)
{
    pseq_temp_remove_all();
    for (size_t k = 0; k < HANDLED; k++)
        if (handled[k] == sig) {
            /* cli_command as it is now: "export exr" once export has
             * dispatched to its subcommand */
            say("pseq ");
            say(cli_command);
            say(tails[k]);
        }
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
        struct sigaction old;
        if (sigaction(handled[k], NULL, &old) == 0 && old.sa_handler != SIG_IGN)
            sigaction(handled[k], &sa, NULL);
    }
}

void signals_hold(sigset_t *was)
{
    sigset_t block;
    sigemptyset(&block);
    for (size_t k = 0; k < HANDLED; k++)
        sigaddset(&block, handled[k]);
    pthread_sigmask(SIG_BLOCK, &block, was);
}

void signals_release(const sigset_t *was)
{
    pthread_sigmask(SIG_SETMASK, was, NULL);
}
