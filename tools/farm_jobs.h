/* farm_jobs.h — the pieces of `pseq farm` (issue 16): which pseq command
 * lines a render, an assembly or a conversion splits into, and the files
 * each leaves, as a pseq_farm_t (libformat/farm/pseq_farm.h) for the
 * library to submit. Every input is checked here, before anything is
 * submitted; problems are one line (cli_error) and a CLI_* status. */
#ifndef PSEQ_TOOLS_FARM_JOBS_H
#define PSEQ_TOOLS_FARM_JOBS_H

#include <stddef.h>
#include <stdint.h>

#include "libformat/farm/pseq_farm.h"

typedef struct farm_render_request {
    const char *scene;       /* the scene file, read in place by every task */
    const char *output;      /* -o, or NULL for the scene's "output" */
    int64_t first, last;     /* --frames, when frames_given */
    int frames_given;
    long long tiles;         /* bands per frame (1: whole frames, no join) */
    long long chunk;         /* frames per task */
    const char *farm_dir;    /* NULL: OUT.farm beside the output */
} farm_render_request_t;

/* Stage "render": one task per chunk of frames × band, `pseq render
 * --frames A-B --tile I/N`; stage "join" (tiles > 1): one task per chunk,
 * `pseq render --frames A-B --assemble N`, reading that chunk's bands. */
int farm_jobs_render(const farm_render_request_t *r, const char *pseq, int cpus, pseq_farm_t *f);

typedef struct farm_batch_request {
    const char *command;     /* "assemble" or "convert" */
    char **inputs;           /* containers, read in place */
    size_t input_count;
    const char *into;        /* outputs into this folder by the input's name, or NULL: beside each input */
    const char *suffix;      /* beside the input: IN minus .pseq, suffix, .pseq */
    char **options;          /* passed to every task (after --) */
    size_t option_count;
    const char *farm_dir;    /* NULL: INTO/pseq-farm-COMMAND, or ./pseq-farm-COMMAND */
} farm_batch_request_t;

/* Stage COMMAND: one task per input, `pseq COMMAND ... IN OUT --force`
 * (--force only clears a stale OUT.partial of a killed task: an OUT that
 * exists is done and not submitted). */
int farm_jobs_batch(const farm_batch_request_t *r, const char *pseq, int cpus, pseq_farm_t *f);

#endif /* PSEQ_TOOLS_FARM_JOBS_H */
