/* farm_internal.h — what the files of libformat/farm share: running a Slurm
 * client (messages go through libformat/util/message.h). Never installed. */
#ifndef PSEQ_FARM_INTERNAL_H
#define PSEQ_FARM_INTERNAL_H

#include <stddef.h>

#include "libformat/util/message.h"
#include "pseq_farm.h"

/* Run argv (argv[0] found on PATH) with stdin from /dev/null and stdout and
 * stderr both read into out[size] (NUL-terminated, cut past size). Returns
 * the exit status (0..255; 128 + signal when killed), or -1 when it could
 * not be started (errno set). */
int farm_command(const char *const *argv, char *out, size_t size);

/* The first line of `text`, without its newline, into line[size]: for
 * one-line messages quoting a client's error. */
const char *farm_first_line(const char *text, char *line, size_t size);

/* The submission and follow-up of farm_run.c. */
pseq_result_t farm_slurm_submit(const char *script, char job_id[32], char message[PSEQ_MESSAGE_SIZE]);
/* Counts of the tasks of job_ids[n] (terminal ones included while the
 * controller remembers them); *active is the number not yet ended. */
pseq_result_t farm_slurm_counts(char (*job_ids)[32], size_t n, pseq_farm_counts_t *counts, size_t *active,
                                char message[PSEQ_MESSAGE_SIZE]);

#endif /* PSEQ_FARM_INTERNAL_H */
