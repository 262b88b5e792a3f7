/* farm_run.c — submit what is still to do, follow it, resubmit what is
 * still missing (pseq_farm.h). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "libformat/farm/farm_internal.h"
#include "pseq_output.h"

static pseq_result_t make_folder(const char *path, char message[PSEQ_MESSAGE_SIZE])
{
    struct stat st;
    if (mkdir(path, 0777) == 0 || (errno == EEXIST && stat(path, &st) == 0 && S_ISDIR(st.st_mode)))
        return PSEQ_OK;
    return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_IO, "%s: %s", path, errno == EEXIST ? "not a folder" : strerror(errno));
}

/* DIR/STAGE.sbatch, appearing only when complete. */
static pseq_result_t write_script(const pseq_farm_t *f, size_t stage, const uint8_t *todo, const char *after,
                                  char *path, size_t size, char message[PSEQ_MESSAGE_SIZE])
{
    snprintf(path, size, "%s/%s.sbatch", f->dir, f->stage[stage].name);
    char *script = pseq_farm_script(f, stage, todo, after);
    if (!script)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory", path);
    pseq_output_t o;
    pseq_result_t rc = pseq_output_begin(&o, path, 1, 0, message);
    if (!rc)
        rc = pseq_output_open(&o, message);
    if (!rc)
        rc = pseq_output_commit(&o, pseq_output_printf(&o, "%s", script) == 0, message);
    else
        pseq_output_abort(&o);
    if (rc && !message[0])
        pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: %s", path, pseq_strerror(rc));
    free(script);
    return rc;
}

static size_t marked(const uint8_t *todo, size_t n)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        k += todo[i];
    return k;
}

static pseq_result_t submit(const pseq_farm_t *f, uint8_t *todo[PSEQ_FARM_MAX_STAGES], int attempt,
                            const pseq_farm_run_options_t *o, pseq_farm_result_t *result,
                            char message[PSEQ_MESSAGE_SIZE])
{
    const char *after = "";
    for (size_t s = 0; s < f->stages; s++) {
        result->last_job[s][0] = 0;
        size_t n = marked(todo[s], f->stage[s].count);
        if (!n)
            continue;
        char path[4200];
        message[0] = 0;
        pseq_result_t rc = write_script(f, s, todo[s], after, path, sizeof path, message);
        if (!rc)
            rc = farm_slurm_submit(path, result->last_job[s], message);
        /* The stage before failed so fast that sbatch refuses a dependency
         * on it: nothing of this stage can run now; a wait notices what is
         * missing and resubmits it. */
        if (rc && s && o->wait && strstr(message, "ependency")) {
            result->last_job[s][0] = 0;
            break;
        }
        if (rc)
            return rc;
        result->submitted += n;
        if (o->submitted)
            o->submitted(o->user, attempt, f->stage[s].name, result->last_job[s], n);
        after = result->last_job[s];
    }
    return PSEQ_OK;
}

static void pause_s(double seconds)
{
    struct timespec t = { (time_t)seconds, (long)((seconds - floor(seconds)) * 1e9) };
    while (nanosleep(&t, &t) != 0 && errno == EINTR)
        ;
}

/* Poll until no task of the attempt's jobs is pending or running. */
static pseq_result_t follow(const pseq_farm_t *f, int attempt, const pseq_farm_run_options_t *o,
                            pseq_farm_result_t *result, char message[PSEQ_MESSAGE_SIZE])
{
    pseq_farm_counts_t last = { (size_t)-1, 0, 0, 0 };
    for (;;) {
        pseq_farm_counts_t c;
        size_t active;
        pseq_result_t rc = farm_slurm_counts(result->last_job, f->stages, &c, &active, message);
        if (rc)
            return rc;
        if (o->progress && memcmp(&c, &last, sizeof c))
            o->progress(o->user, attempt, &c);
        last = c;
        if (!active)
            return PSEQ_OK;
        pause_s(o->poll_s > 0 ? o->poll_s : 2);
    }
}

pseq_result_t pseq_farm_run(pseq_farm_t *f, const pseq_farm_run_options_t *o, pseq_farm_result_t *result,
                            char message[PSEQ_MESSAGE_SIZE])
{
    memset(result, 0, sizeof *result);
    uint8_t *todo[PSEQ_FARM_MAX_STAGES] = { 0 };
    pseq_result_t rc = PSEQ_OK;
    for (size_t s = 0; s < f->stages && !rc; s++)
        if (!(todo[s] = malloc(f->stage[s].count ? f->stage[s].count : 1)))
            rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory", f->dir);
    if (rc || !pseq_farm_todo(f, todo) || (rc = pseq_farm_check_cluster(f, message)))
        goto done;
    char logs[4200];
    snprintf(logs, sizeof logs, "%s/logs", f->dir);
    if ((rc = make_folder(f->dir, message)) || (rc = make_folder(logs, message)))
        goto done;
    for (int attempt = 1;; attempt++) {
        result->attempts = attempt;
        if ((rc = submit(f, todo, attempt, o, result, message)) || !o->wait)
            break;
        if ((rc = follow(f, attempt, o, result, message)))
            break;
        if (!pseq_farm_todo(f, todo) || attempt > o->retry)
            break;
    }
done:
    if (f->stages && todo[f->stages - 1])
        result->missing = marked(todo[f->stages - 1], f->stage[f->stages - 1].count);
    for (size_t s = 0; s < f->stages; s++)
        free(todo[s]);
    return rc;
}
