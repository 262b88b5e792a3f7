/* cmd_export.h — the subcommands of `pseq export` (tools/cmd_export_*.c). */
#ifndef PSEQ_CMD_EXPORT_H
#define PSEQ_CMD_EXPORT_H

int cmd_export_exr(int argc, char **argv);
int cmd_export_vdb(int argc, char **argv);
int cmd_export_lights(int argc, char **argv);

/* cli_progress as a pseq_progress_fn; `user` is the label. */
void cmd_export_progress(void *user, uint64_t done, uint64_t total);

#endif /* PSEQ_CMD_EXPORT_H */
