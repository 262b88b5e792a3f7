/* pseq_farm.h — running many independent pieces of work on a Slurm cluster
 * (issue 16): a farm is a list of stages, each a Slurm job array of tasks;
 * a task is one command line and the files it leaves when it is done.
 * Stage k+1 waits for stage k (afterok, --kill-on-invalid-dep=yes: a failed
 * piece cancels what depends on it instead of leaving it pending for ever).
 *
 * "Present means done": every pseq command writes its outputs under a
 * temporary name and renames them into place when complete (pseq_output.h),
 * so a task whose outputs all exist needs no rerun, and one killed by the
 * scheduler (time limit, node failure, scancel) left nothing under its
 * outputs' names. Submitting a farm submits only the tasks still needed; a
 * wait follows them with squeue and resubmits what is still missing up to
 * `retry` times (our resubmission, not Slurm's requeue).
 *
 * The library writes the batch scripts and runs Slurm's own clients (sinfo,
 * scontrol, sbatch, squeue): it knows nothing of what the tasks compute.
 * Never installed. Messages are one line (PSEQ_MESSAGE_SIZE). */
#ifndef PSEQ_FARM_H
#define PSEQ_FARM_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"

#define PSEQ_FARM_MAX_STAGES 2

typedef struct pseq_farm_task {
    char **argv;          /* the command, NULL-terminated (owned) */
    char **outputs;       /* files it leaves when done (owned) */
    size_t output_count;
    char **inputs;        /* outputs of the stage before that it reads (owned) */
    size_t input_count;
    char *label;          /* for reports: "frames 4-7, band 1 of 2" (owned) */
} pseq_farm_task_t;

typedef struct pseq_farm_stage {
    char name[32];        /* "render", "join": DIR/NAME.sbatch, DIR/logs/NAME-JOB_TASK.log */
    pseq_farm_task_t *task;
    size_t count, capacity;
} pseq_farm_stage_t;

typedef struct pseq_farm {
    char dir[4096];       /* absolute: the scripts and DIR/logs/ */
    char workdir[4096];   /* absolute: where the tasks run (relative paths in argv and outputs) */
    char job_name[64];    /* pseq-farm-<hash of dir>: finds this farm's jobs in the queue */
    char partition[128];  /* "" for the cluster's default */
    int cpus_per_task;    /* Slurm --cpus-per-task (at least 1) */
    pseq_farm_stage_t stage[PSEQ_FARM_MAX_STAGES];
    size_t stages;
} pseq_farm_t;

/* Start a farm whose scripts and logs go to `dir` (made absolute against
 * the current folder, which is where the tasks will run). Creates nothing.
 * PSEQ_ERR_INVALID_ARGUMENT (path too long) or PSEQ_ERR_IO (no current
 * folder) with the message. */
pseq_result_t pseq_farm_init(pseq_farm_t *f, const char *dir, char message[PSEQ_MESSAGE_SIZE]);

/* Append a stage named `name`; its index in *stage. PSEQ_ERR_LIMIT past
 * PSEQ_FARM_MAX_STAGES. */
pseq_result_t pseq_farm_add_stage(pseq_farm_t *f, const char *name, size_t *stage);

/* Append a task to `stage`, copying every string (argv NULL-terminated).
 * PSEQ_ERR_OUT_OF_MEMORY. */
pseq_result_t pseq_farm_add_task(pseq_farm_t *f, size_t stage, const char *label, const char *const *argv,
                                 const char *const *outputs, size_t output_count, const char *const *inputs,
                                 size_t input_count);

/* Free every task; the farm can be initialized again. NULL is fine. */
void pseq_farm_free(pseq_farm_t *f);

/* ---- What is still to do (farm_plan.c) ---- */

/* todo[s][i] (caller allocates: one byte per task of each stage) says
 * whether task i of stage s must run: some output is missing, and it is in
 * the last stage or a task of a later stage that must run reads one of its
 * outputs. Returns the number of tasks to run. */
size_t pseq_farm_todo(const pseq_farm_t *f, uint8_t *todo[PSEQ_FARM_MAX_STAGES]);

/* The task indices marked in todo[0..count) as Slurm's --array list:
 * "0-3,7,9-11". Returns the length written (truncated past `size`). */
size_t pseq_farm_array_spec(const uint8_t *todo, size_t count, char *text, size_t size);

/* ---- Batch scripts (farm_script.c) ---- */

/* The batch script of `stage` for the tasks marked in `todo`: #SBATCH lines
 * (job name, array, log files, working folder, partition, cpus and, with a
 * non-empty `after_job`, the afterok dependency on it with
 * --kill-on-invalid-dep=yes) and one exec'ed command per task index.
 * Returns a malloc'ed string (free it), or NULL when out of memory. */
char *pseq_farm_script(const pseq_farm_t *f, size_t stage, const uint8_t *todo, const char *after_job);

/* ---- Slurm (farm_slurm.c) ---- */

/* Before anything is submitted: the controller answers (sinfo), the farm's
 * partition exists, no job of this farm is still queued or running (a
 * second submission would render the same pieces twice), and the largest
 * task index fits the cluster's MaxArraySize. One line in `message`:
 * PSEQ_ERR_IO (unreachable), PSEQ_ERR_NOT_FOUND (partition),
 * PSEQ_ERR_STATE (jobs still active), PSEQ_ERR_LIMIT (array too large). */
pseq_result_t pseq_farm_check_cluster(const pseq_farm_t *f, char message[PSEQ_MESSAGE_SIZE]);

/* How the tasks of one submission stand, as squeue reports them. */
typedef struct pseq_farm_counts {
    size_t pending, running, done, failed; /* failed: any end but COMPLETED */
} pseq_farm_counts_t;

/* ---- Submitting and following (farm_run.c) ---- */

typedef struct pseq_farm_run_options {
    int wait;           /* follow the jobs until every task has ended */
    int retry;          /* with wait: resubmit what is still missing up to this many times */
    double poll_s;      /* seconds between squeue polls (default 2) */
    /* called once per submitted stage with its job id */
    void (*submitted)(void *user, int attempt, const char *stage, const char *job_id, size_t tasks);
    /* called on every poll whose counts changed */
    void (*progress)(void *user, int attempt, const pseq_farm_counts_t *counts);
    void *user;
} pseq_farm_run_options_t;

/* What is still missing after the last attempt. */
typedef struct pseq_farm_result {
    size_t submitted;   /* tasks submitted over every attempt */
    size_t missing;     /* tasks of the last stage still to do (0: every output is there) */
    int attempts;       /* submissions made (0: nothing was missing) */
    char last_job[PSEQ_FARM_MAX_STAGES][32]; /* the last attempt's job ids ("" where none) */
} pseq_farm_result_t;

/* Check the cluster, then submit the tasks still to do (writing
 * DIR/STAGE.sbatch atomically and making DIR/logs/), and with options->wait
 * follow them, resubmitting what is still missing up to options->retry
 * times. PSEQ_OK when the submissions (and the following) went through:
 * result->missing then says whether every output is there — run
 * pseq_farm_todo for which are not, and pseq_farm_log_path for the logs of
 * the last attempt. Otherwise pseq_farm_check_cluster's code, or PSEQ_ERR_IO
 * (a script could not be written, sbatch or squeue failed), with the
 * message. */
pseq_result_t pseq_farm_run(pseq_farm_t *f, const pseq_farm_run_options_t *options, pseq_farm_result_t *result,
                            char message[PSEQ_MESSAGE_SIZE]);

/* The log file of task `index` of job `job_id` of `stage` (path, PATH_MAX). */
void pseq_farm_log_path(const pseq_farm_t *f, size_t stage, const char *job_id, size_t index, char *path,
                        size_t size);

#endif /* PSEQ_FARM_H */
