/* cmd_capture.h — the subcommands of `pseq capture` (tools/cmd_capture.c
 * dispatches), one line each, each in tools/cmd_capture_<name>.c. */
#ifndef PSEQ_CMD_CAPTURE_H
#define PSEQ_CMD_CAPTURE_H

/* simulate (tools/cmd_capture_simulate.c) */
int cmd_capture_simulate(int argc, char **argv);

/* record (tools/cmd_capture_record.c) */

#endif /* PSEQ_CMD_CAPTURE_H */
