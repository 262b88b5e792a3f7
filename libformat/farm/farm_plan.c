/* farm_plan.c — a farm's stages and tasks, and which tasks are still to do
 * (pseq_farm.h): a task is done when every output it leaves exists, since
 * outputs appear only when complete (pseq_output.h). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "libformat/farm/farm_internal.h"

pseq_result_t pseq_farm_init(pseq_farm_t *f, const char *dir, char message[PSEQ_MESSAGE_SIZE])
{
    memset(f, 0, sizeof *f);
    f->cpus_per_task = 1;
    if (!getcwd(f->workdir, sizeof f->workdir))
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_IO, "the current folder: %s", strerror(errno));
    int n = dir[0] == '/' ? snprintf(f->dir, sizeof f->dir, "%s", dir)
                          : snprintf(f->dir, sizeof f->dir, "%s/%s", f->workdir, dir);
    if (n < 0 || (size_t)n >= sizeof f->dir)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "%s: path too long", dir);
    while (n > 1 && f->dir[n - 1] == '/')
        f->dir[--n] = 0;
    /* One name for every job of this farm, whatever the spelling of dir, so
     * a second submission finds the first one's jobs in the queue. */
    snprintf(f->job_name, sizeof f->job_name, "pseq-farm-%08llx",
             (unsigned long long)(pseq_hash64(f->dir, (size_t)n) & 0xffffffffu));
    return PSEQ_OK;
}

pseq_result_t pseq_farm_add_stage(pseq_farm_t *f, const char *name, size_t *stage)
{
    if (f->stages == PSEQ_FARM_MAX_STAGES)
        return PSEQ_ERR_LIMIT;
    pseq_farm_stage_t *s = &f->stage[f->stages];
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "%s", name);
    *stage = f->stages++;
    return PSEQ_OK;
}

/* A NULL-terminated copy of list[n] (n: count, or SIZE_MAX for NULL-terminated). */
static char **copy_list(const char *const *list, size_t n)
{
    if (n == SIZE_MAX)
        for (n = 0; list[n]; n++)
            ;
    char **copy = calloc(n + 1, sizeof *copy);
    for (size_t i = 0; copy && i < n; i++)
        if (!(copy[i] = strdup(list[i]))) {
            while (i)
                free(copy[--i]);
            free(copy);
            return NULL;
        }
    return copy;
}

static void free_list(char **list)
{
    for (size_t i = 0; list && list[i]; i++)
        free(list[i]);
    free(list);
}

static void free_task(pseq_farm_task_t *t)
{
    free_list(t->argv);
    free_list(t->outputs);
    free_list(t->inputs);
    free(t->label);
    memset(t, 0, sizeof *t);
}

pseq_result_t pseq_farm_add_task(pseq_farm_t *f, size_t stage, const char *label, const char *const *argv,
                                 const char *const *outputs, size_t output_count, const char *const *inputs,
                                 size_t input_count)
{
    if (stage >= f->stages)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_farm_stage_t *s = &f->stage[stage];
    if (s->count == s->capacity) {
        size_t capacity = s->capacity ? 2 * s->capacity : 16;
        pseq_farm_task_t *grown = realloc(s->task, capacity * sizeof *grown);
        if (!grown)
            return PSEQ_ERR_OUT_OF_MEMORY;
        s->task = grown, s->capacity = capacity;
    }
    pseq_farm_task_t t = { copy_list(argv, SIZE_MAX), copy_list(outputs, output_count), output_count,
                           copy_list(inputs, input_count), input_count, strdup(label) };
    if (!t.argv || !t.outputs || !t.inputs || !t.label) {
        free_task(&t);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    s->task[s->count++] = t;
    return PSEQ_OK;
}

void pseq_farm_free(pseq_farm_t *f)
{
    if (!f)
        return;
    for (size_t s = 0; s < f->stages; s++) {
        for (size_t i = 0; i < f->stage[s].count; i++)
            free_task(&f->stage[s].task[i]);
        free(f->stage[s].task);
    }
    memset(f, 0, sizeof *f);
}

/* Relative names are the tasks' own: resolved against the farm's working folder. */
static int exists(const pseq_farm_t *f, const char *path)
{
    char full[8192];
    struct stat st;
    if (path[0] != '/' && snprintf(full, sizeof full, "%s/%s", f->workdir, path) < (int)sizeof full)
        path = full;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static int all_exist(const pseq_farm_t *f, char **paths, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!exists(f, paths[i]))
            return 0;
    return 1;
}

typedef struct producer {
    const char *path;
    size_t task;
} producer_t;

static int by_path(const void *a, const void *b)
{
    return strcmp(((const producer_t *)a)->path, ((const producer_t *)b)->path);
}

size_t pseq_farm_todo(const pseq_farm_t *f, uint8_t *todo[PSEQ_FARM_MAX_STAGES])
{
    size_t total = 0;
    for (size_t s = f->stages; s-- > 0;) {
        const pseq_farm_stage_t *st = &f->stage[s];
        memset(todo[s], 0, st->count);
        if (s + 1 == f->stages) {
            for (size_t i = 0; i < st->count; i++)
                total += todo[s][i] = !all_exist(f, st->task[i].outputs, st->task[i].output_count);
            continue;
        }
        /* Which task of this stage makes each file; a missing input of a
         * later task still to do makes its producer needed. */
        size_t n = 0;
        for (size_t i = 0; i < st->count; i++)
            n += st->task[i].output_count;
        producer_t *p = malloc((n ? n : 1) * sizeof *p);
        if (!p) { /* without the table every unfinished task is needed: more work, never less */
            for (size_t i = 0; i < st->count; i++)
                total += todo[s][i] = !all_exist(f, st->task[i].outputs, st->task[i].output_count);
            continue;
        }
        n = 0;
        for (size_t i = 0; i < st->count; i++)
            for (size_t k = 0; k < st->task[i].output_count; k++)
                p[n++] = (producer_t){ st->task[i].outputs[k], i };
        qsort(p, n, sizeof *p, by_path);
        const pseq_farm_stage_t *next = &f->stage[s + 1];
        for (size_t j = 0; j < next->count; j++) {
            if (!todo[s + 1][j])
                continue;
            for (size_t k = 0; k < next->task[j].input_count; k++) {
                producer_t key = { next->task[j].inputs[k], 0 };
                producer_t *hit = bsearch(&key, p, n, sizeof *p, by_path);
                if (hit && !todo[s][hit->task] && !exists(f, key.path)) {
                    todo[s][hit->task] = 1;
                    total++;
                }
            }
        }
        free(p);
    }
    return total;
}

size_t pseq_farm_array_spec(const uint8_t *todo, size_t count, char *text, size_t size)
{
    size_t used = 0;
    if (size)
        text[0] = 0;
    for (size_t i = 0; i < count; i++) {
        if (!todo[i])
            continue;
        size_t j = i;
        while (j + 1 < count && todo[j + 1])
            j++;
        char piece[48];
        int n = j > i ? snprintf(piece, sizeof piece, "%s%zu-%zu", used ? "," : "", i, j)
                      : snprintf(piece, sizeof piece, "%s%zu", used ? "," : "", i);
        if (used + (size_t)n < size)
            memcpy(text + used, piece, (size_t)n + 1);
        used += (size_t)n;
        i = j;
    }
    return used;
}

void pseq_farm_log_path(const pseq_farm_t *f, size_t stage, const char *job_id, size_t index, char *path,
                        size_t size)
{
    snprintf(path, size, "%s/logs/%s-%s_%zu.log", f->dir, f->stage[stage].name, job_id, index);
}
