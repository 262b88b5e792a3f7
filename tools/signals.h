/* signals.h — how a pseq command ends on SIGINT, SIGTERM or SIGHUP: its
 * temporary files removed, exit status 128 + the signal (README, "What is
 * guaranteed"). */
#ifndef PSEQ_SIGNALS_H
#define PSEQ_SIGNALS_H

#include <signal.h>

/* Install the handlers, for signals not ignored on entry (a background job
 * of a script keeps ignoring SIGINT, as it would without them). Commands
 * that end cleanly on a signal (capture record) install their own after. */
void signals_install(void);

/* Hold the handled signals off (they wait, pending) while a temporary whose
 * name is only known once it exists (mkdtemp) is made and registered, so
 * that a signal between the two cannot leave it behind; release delivers
 * what came meanwhile. */
void signals_hold(sigset_t *was);
void signals_release(const sigset_t *was);

#endif /* PSEQ_SIGNALS_H */
