/* cmd_capture.h — the `pseq capture` subcommands, one line each; each lives
 * in tools/cmd_capture_<name>.c and is listed in cmd_capture.c's table. */
#ifndef PSEQ_CMD_CAPTURE_H
#define PSEQ_CMD_CAPTURE_H

int cmd_capture_simulate(int argc, char **argv);
int cmd_capture_record(int argc, char **argv);

#endif /* PSEQ_CMD_CAPTURE_H */
