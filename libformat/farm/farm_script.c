/* farm_script.c — the batch script of one stage (pseq_farm.h): sbatch reads
 * its options from the #SBATCH lines, so the script alone says how it was
 * submitted; Slurm runs it once per array index, and the index picks the
 * task's command. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/farm/farm_internal.h"

typedef struct text {
    char *data;
    size_t used, capacity;
    int failed;
} text_t;

static void add(text_t *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void add(text_t *t, const char *fmt, ...)
{
    for (int pass = 0; pass < 2 && !t->failed; pass++) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(t->data ? t->data + t->used : NULL, t->data ? t->capacity - t->used : 0, fmt, ap);
        va_end(ap);
        if (n < 0) {
            t->failed = 1;
        } else if (t->data && t->used + (size_t)n < t->capacity) {
            t->used += (size_t)n;
            return;
        } else {
            size_t capacity = t->capacity ? t->capacity : 4096;
            while (capacity <= t->used + (size_t)n)
                capacity *= 2;
            char *grown = realloc(t->data, capacity);
            if (!grown)
                t->failed = 1;
            else
                t->data = grown, t->capacity = capacity;
        }
    }
}

/* One word for sh: in single quotes, each ' written as '\''. */
static void add_word(text_t *t, const char *word)
{
    add(t, "'");
    for (const char *q; (q = strchr(word, '\'')); word = q + 1)
        add(t, "%.*s'\\''", (int)(q - word), word);
    add(t, "%s'", word);
}

char *pseq_farm_script(const pseq_farm_t *f, size_t stage, const uint8_t *todo, const char *after_job)
{
    const pseq_farm_stage_t *s = &f->stage[stage];
    size_t spec_size = pseq_farm_array_spec(todo, s->count, NULL, 0) + 1;
    char *spec = malloc(spec_size);
    if (!spec)
        return NULL;
    pseq_farm_array_spec(todo, s->count, spec, spec_size);
    text_t t = { 0 };
    add(&t, "#!/bin/sh\n");
    add(&t, "# pseq farm, stage '%s': %zu tasks, one per array index (written by pseq %s)\n", s->name, s->count,
        pseq_version_string());
    add(&t, "#SBATCH --job-name=%s\n", f->job_name);
    add(&t, "#SBATCH --array=%s\n", spec);
    add(&t, "#SBATCH --output=%s/logs/%s-%%A_%%a.log\n", f->dir, s->name);
    add(&t, "#SBATCH --chdir=%s\n", f->workdir);
    add(&t, "#SBATCH --cpus-per-task=%d\n", f->cpus_per_task);
    /* a failed task is resubmitted by pseq farm, which knows what is missing */
    add(&t, "#SBATCH --no-requeue\n");
    if (f->partition[0])
        add(&t, "#SBATCH --partition=%s\n", f->partition);
    if (after_job && after_job[0]) {
        add(&t, "#SBATCH --dependency=afterok:%s\n", after_job);
        add(&t, "#SBATCH --kill-on-invalid-dep=yes\n");
    }
    add(&t, "case \"$SLURM_ARRAY_TASK_ID\" in\n");
    for (size_t i = 0; i < s->count; i++) {
        if (!todo[i])
            continue;
        add(&t, "# %s\n%zu) exec", s->task[i].label, i);
        for (char **a = s->task[i].argv; *a; a++) {
            add(&t, " ");
            add_word(&t, *a);
        }
        add(&t, " ;;\n");
    }
    add(&t, "*) echo \"pseq farm: no task $SLURM_ARRAY_TASK_ID in $0\" >&2; exit 2 ;;\n");
    add(&t, "esac\n");
    free(spec);
    if (t.failed) {
        free(t.data);
        return NULL;
    }
    return t.data;
}
