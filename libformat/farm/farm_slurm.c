/* farm_slurm.c — asking Slurm through its own clients: sinfo (is the
 * controller there, which partitions), scontrol (MaxArraySize), squeue
 * (this farm's jobs and how their tasks stand), sbatch (submit). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/farm/farm_internal.h"

#define OUTPUT_SIZE (1 << 20)

/* Run a client into a fresh buffer (*out, free it). Its exit status, or -1
 * after the message when it could not be run. */
static int run(const char *const *argv, char **out, char message[PSEQ_MESSAGE_SIZE])
{
    *out = malloc(OUTPUT_SIZE);
    if (!*out) {
        pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory", argv[0]);
        return -1;
    }
    int status = farm_command(argv, *out, OUTPUT_SIZE);
    if (status < 0)
        pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_IO, "%s: %s (is Slurm's client installed? Debian: slurm-client)", argv[0],
                 strerror(errno));
    return status;
}

/* Is `name` one of the whitespace-separated words of `list`? */
static int has_word(const char *list, const char *name)
{
    size_t n = strlen(name);
    for (const char *p = list; (p = strstr(p, name)); p += n)
        if ((p == list || strchr(" \t\n", p[-1])) && strchr(" \t\n", p[n]))
            return 1;
    return 0;
}

static pseq_result_t check_partition(const char *partition, char message[PSEQ_MESSAGE_SIZE])
{
    const char *argv[] = { "sinfo", "--noheader", "--format=%R", NULL };
    char *out, line[300];
    int status = run(argv, &out, message);
    if (status < 0) {
        free(out);
        return PSEQ_ERR_IO;
    }
    pseq_result_t rc = PSEQ_OK;
    if (status != 0)
        rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_IO, "the Slurm controller does not answer: %s",
                      farm_first_line(out, line, sizeof line));
    else if (partition[0] && !has_word(out, partition)) {
        for (char *c = out; *c; c++)
            if (*c == '\n')
                *c = c[1] ? ' ' : 0;
        rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "partition '%s' does not exist (the cluster has: %s)", partition,
                      out);
    }
    free(out);
    return rc;
}

/* This farm's jobs still queued or running, by name, as "12 13" into ids. */
static pseq_result_t active_jobs(const pseq_farm_t *f, char *ids, size_t size, char message[PSEQ_MESSAGE_SIZE])
{
    char name[96], *out, line[300];
    snprintf(name, sizeof name, "--name=%s", f->job_name);
    const char *argv[] = { "squeue", "--noheader", name, "--format=%F", NULL };
    int status = run(argv, &out, message);
    if (status != 0) {
        if (status > 0)
            pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_IO, "squeue: %s", farm_first_line(out, line, sizeof line));
        free(out);
        return PSEQ_ERR_IO;
    }
    size_t used = 0;
    ids[0] = 0;
    for (char *tok = strtok(out, " \n"); tok; tok = strtok(NULL, " \n"))
        if (!has_word(ids, tok) && used + strlen(tok) + 2 < size)
            used += (size_t)snprintf(ids + used, size - used, "%s%s", used ? " " : "", tok);
    free(out);
    return PSEQ_OK;
}

/* MaxArraySize of `scontrol show config` (Slurm's default 1001 when absent). */
static long max_array_size(void)
{
    const char *argv[] = { "scontrol", "show", "config", NULL };
    char *out, message[PSEQ_MESSAGE_SIZE];
    long max = 1001;
    if (run(argv, &out, message) == 0) {
        const char *p = strstr(out, "MaxArraySize");
        if (p && (p = strchr(p, '=')))
            max = strtol(p + 1, NULL, 10);
    }
    free(out);
    return max;
}

pseq_result_t pseq_farm_check_cluster(const pseq_farm_t *f, char message[PSEQ_MESSAGE_SIZE])
{
    pseq_result_t rc = check_partition(f->partition, message);
    if (rc)
        return rc;
    char ids[256];
    if ((rc = active_jobs(f, ids, sizeof ids, message)))
        return rc;
    if (ids[0])
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_STATE,
                        "%s: jobs %s of this farm are still queued or running; wait for them or scancel them",
                        f->dir, ids);
    size_t largest = 0;
    for (size_t s = 0; s < f->stages; s++)
        if (f->stage[s].count > largest)
            largest = f->stage[s].count;
    long max = max_array_size();
    if (max > 0 && largest > (size_t)max)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_LIMIT,
                        "%zu tasks in one job array, but the cluster's MaxArraySize is %ld: use larger pieces",
                        largest, max);
    return PSEQ_OK;
}

pseq_result_t farm_slurm_submit(const char *script, char job_id[32], char message[PSEQ_MESSAGE_SIZE])
{
    const char *argv[] = { "sbatch", "--parsable", script, NULL };
    char *out, line[300];
    int status = run(argv, &out, message);
    if (status < 0) {
        free(out);
        return PSEQ_ERR_IO;
    }
    /* --parsable prints "JOBID" or "JOBID;CLUSTER" */
    char *end = NULL;
    long id = strtol(out, &end, 10);
    pseq_result_t rc = PSEQ_OK;
    if (status != 0 || id <= 0 || (*end && *end != ';' && *end != '\n'))
        rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_IO, "sbatch %s: %s", script, farm_first_line(out, line, sizeof line));
    else
        snprintf(job_id, 32, "%ld", id);
    free(out);
    return rc;
}

/* Slurm's job states that are an end (squeue(1), JOB STATE CODES). */
static int ended(const char *state, int *completed)
{
    static const char *const ends[] = { "COMPLETED", "FAILED",    "CANCELLED", "TIMEOUT",    "NODE_FAIL",
                                        "PREEMPTED", "BOOT_FAIL", "DEADLINE",  "OUT_OF_MEMORY", "REVOKED",
                                        "SPECIAL_EXIT" };
    *completed = !strcmp(state, "COMPLETED");
    for (size_t i = 0; i < sizeof ends / sizeof ends[0]; i++)
        if (!strcmp(state, ends[i]))
            return 1;
    return 0;
}

pseq_result_t farm_slurm_counts(char (*job_ids)[32], size_t n, pseq_farm_counts_t *counts, size_t *active,
                                char message[PSEQ_MESSAGE_SIZE])
{
    char jobs[40 * PSEQ_FARM_MAX_STAGES + 16] = "--jobs=", *out, line[300];
    for (size_t i = 0; i < n; i++)
        if (job_ids[i][0])
            snprintf(jobs + strlen(jobs), sizeof jobs - strlen(jobs), "%s%s", jobs[7] ? "," : "", job_ids[i]);
    memset(counts, 0, sizeof *counts);
    *active = 0;
    if (!jobs[7])
        return PSEQ_OK;
    const char *argv[] = { "squeue", "--noheader", "--array", "--states=all", jobs, "--format=%i %T", NULL };
    int status = run(argv, &out, message);
    if (status < 0) {
        free(out);
        return PSEQ_ERR_IO;
    }
    /* Jobs the controller has forgotten (MinJobAge) have ended: "Invalid job id". */
    if (status != 0 && !strstr(out, "Invalid job id")) {
        pseq_result_t rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_IO, "squeue: %s", farm_first_line(out, line, sizeof line));
        free(out);
        return rc;
    }
    for (char *l = status ? NULL : strtok(out, "\n"); l; l = strtok(NULL, "\n")) {
        char state[64];
        int completed;
        if (sscanf(l, "%*s %63s", state) != 1)
            continue;
        if (ended(state, &completed))
            completed ? counts->done++ : counts->failed++;
        else if (!strcmp(state, "RUNNING") || !strcmp(state, "COMPLETING") || !strcmp(state, "CONFIGURING"))
            counts->running++, (*active)++;
        else
            counts->pending++, (*active)++;
    }
    free(out);
    return PSEQ_OK;
}
