/* signals.h — how a pseq command ends on SIGINT, SIGTERM or SIGHUP: its
 * temporary files removed, exit status 128 + the signal (README, "What is
 * guaranteed"). */
#ifndef PSEQ_SIGNALS_H
#define PSEQ_SIGNALS_H

/* Install the handlers, for signals not ignored on entry (a background job
 * of a script keeps ignoring SIGINT, as it would without them). Commands
 * that end cleanly on a signal (capture record) install their own after. */
void signals_install(void);

#endif /* PSEQ_SIGNALS_H */
