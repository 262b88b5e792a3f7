/* farm_jobs.c — see farm_jobs.h. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "farm_jobs.h"
#include "range.h"
#include "render/render_names.h"
#include "render/render_output.h"
#include "render/scene_file.h"

/* The farm itself: its folder (scripts and logs) must be writable, or be
 * made in a writable folder; checked now, before any work. */
static int farm_begin(pseq_farm_t *f, const char *dir, int cpus)
{
    char message[PSEQ_MESSAGE_SIZE];
    if (pseq_farm_init(f, dir, message)) {
        cli_error("%s", message);
        return CLI_FAILED;
    }
    f->cpus_per_task = cpus;
    struct stat st;
    if (stat(f->dir, &st) != 0)
        return cli_check_output(f->dir, 1);
    if (!S_ISDIR(st.st_mode)) {
        cli_error("%s: not a folder (the farm's scripts and logs go there)", f->dir);
        return CLI_FAILED;
    }
    if (access(f->dir, W_OK | X_OK) != 0) {
        cli_error("%s: cannot write in it: %s", f->dir, strerror(errno));
        return CLI_FAILED;
    }
    return CLI_OK;
}

static int add_task(pseq_farm_t *f, size_t stage, const char *label, const char *const *argv, char **outputs,
                    size_t n_outputs, char **inputs, size_t n_inputs)
{
    if (!pseq_farm_add_task(f, stage, label, argv, (const char *const *)outputs, n_outputs,
                            (const char *const *)inputs, n_inputs))
        return CLI_OK;
    cli_error("%s: out of memory", f->dir);
    return CLI_FAILED;
}

/* n paths of PATH_MAX each, in one block (free the block). */
static char **path_table(size_t n)
{
    char **t = malloc(n * (sizeof *t + PATH_MAX));
    for (size_t i = 0; t && i < n; i++)
        t[i] = (char *)(t + n) + i * PATH_MAX;
    return t;
}

/* "frame 3" or "frames 4-7", and ", band I of N" for a band. */
static void chunk_label(char *label, size_t size, int64_t a, int64_t b, long long band, long long tiles)
{
    int n = a == b ? snprintf(label, size, "frame %lld", (long long)a)
                   : snprintf(label, size, "frames %lld-%lld", (long long)a, (long long)b);
    if (band >= 0 && n > 0 && (size_t)n < size)
        snprintf(label + n, size - (size_t)n, ", band %lld of %lld", band, tiles);
}

/* The render and join tasks of frames [a, b]. */
static int render_chunk(const farm_render_request_t *r, const char *pseq, const char *out, int animated,
                        const char *cpus, int64_t a, int64_t b, pseq_farm_t *f)
{
    size_t frames = (size_t)(b - a + 1), tiles = (size_t)r->tiles;
    char range[64], tile[64], assemble[32], label[128];
    snprintf(range, sizeof range, "%lld-%lld", (long long)a, (long long)b);
    char **finals = path_table(2 * frames), **bands = path_table(frames * tiles);
    int rc = finals && bands ? CLI_OK : CLI_FAILED;
    if (rc)
        cli_error("%s: out of memory", f->dir);
    for (size_t k = 0; k < frames && !rc; k++) {
        render_frame_paths(out, animated, a + (int64_t)k, 0, 0, finals[2 * k], finals[2 * k + 1]);
        for (size_t i = 0; i < tiles && tiles > 1; i++) {
            char unused[PATH_MAX];
            render_frame_paths(out, animated, a + (int64_t)k, (long long)i, r->tiles, bands[k * tiles + i], unused);
        }
    }
    for (size_t i = 0; i < tiles && !rc; i++) {
        snprintf(tile, sizeof tile, "%zu/%lld", i, r->tiles);
        const char *argv[] = { pseq, "render", "-q", "--threads", cpus, "--frames", range, "-o", out,
                               r->scene, NULL, NULL, NULL };
        if (tiles > 1) {
            argv[9] = "--tile", argv[10] = tile, argv[11] = r->scene;
            chunk_label(label, sizeof label, a, b, (long long)i, r->tiles);
            /* a band task leaves its band of each frame */
            char **mine = path_table(frames);
            rc = mine ? CLI_OK : CLI_FAILED;
            for (size_t k = 0; k < frames && !rc; k++)
                snprintf(mine[k], PATH_MAX, "%s", bands[k * tiles + i]);
            if (!rc)
                rc = add_task(f, 0, label, argv, mine, frames, NULL, 0);
            free(mine);
        } else {
            chunk_label(label, sizeof label, a, b, -1, 0);
            rc = add_task(f, 0, label, argv, finals, 2 * frames, NULL, 0);
        }
    }
    if (!rc && tiles > 1) {
        snprintf(assemble, sizeof assemble, "%lld", r->tiles);
        const char *argv[] = { pseq, "render", "-q", "--frames", range, "--assemble", assemble, "-o", out, r->scene,
                               NULL };
        chunk_label(label, sizeof label, a, b, -1, 0);
        rc = add_task(f, 1, label, argv, finals, 2 * frames, bands, frames * tiles);
    }
    free(finals);
    free(bands);
    return rc;
}

int farm_jobs_render(const farm_render_request_t *r, const char *pseq, int cpus, pseq_farm_t *f)
{
    scene_file_t sf;
    char message[512];
    /* the scene must parse and its volume open here, before any task is
     * submitted that would fail the same way on every node */
    if (scene_file_load(r->scene, NULL, &sf, message)) {
        cli_error("%s", message);
        return CLI_FAILED;
    }
    int rc = CLI_OK;
    const char *out = r->output ? r->output : sf.output;
    int animated = sf.frame_last > sf.frame_first;
    int64_t first = r->frames_given ? r->first : sf.frame_first, last = r->frames_given ? r->last : sf.frame_last;
    char dir[PATH_MAX], cpus_text[16];
    snprintf(cpus_text, sizeof cpus_text, "%d", cpus);
    if (!out[0]) {
        cli_error("%s: output: not given (add \"output\" to the scene or use -o FILE.exr)", r->scene);
        rc = CLI_USAGE;
    } else if (first < sf.frame_first || last > sf.frame_last) {
        cli_error("%s: --frames %lld-%lld: the scene's render.frames are %lld-%lld", r->scene, (long long)first,
                  (long long)last, (long long)sf.frame_first, (long long)sf.frame_last);
        rc = CLI_USAGE;
    } else if ((uint64_t)r->tiles > sf.camera.height) {
        /* band i of n is rows [i·h/n, (i+1)·h/n): some are empty past one band per row */
        cli_error("%s: --tiles %lld: the image has only %u rows", r->scene, r->tiles, sf.camera.height);
        rc = CLI_USAGE;
    } else if ((rc = cli_check_output(out, 1)) == CLI_OK) {
        sibling_path(out, ".farm", "", dir, sizeof dir);
        rc = farm_begin(f, r->farm_dir ? r->farm_dir : dir, cpus);
    }
    if (!rc && !pseq_env_volume_is_mapped(sf.volume))
        cli_warn("%s: the probe volume is compressed: every task decodes it into memory instead of mapping it "
                 "(pseq convert --codec none makes it mappable)", r->scene);
    size_t stage;
    if (!rc && (pseq_farm_add_stage(f, "render", &stage) || (r->tiles > 1 && pseq_farm_add_stage(f, "join", &stage))))
        rc = CLI_FAILED;
    for (int64_t a = first; a <= last && !rc; a += r->chunk) {
        int64_t b = last - a < r->chunk ? last : a + r->chunk - 1;
        rc = render_chunk(r, pseq, out, animated, cpus_text, a, b, f);
    }
    scene_file_free(&sf);
    return rc;
}

/* OUT of input `in`: INTO/NAME, or beside it as IN minus .pseq + suffix + .pseq. */
static int batch_output(const farm_batch_request_t *r, const char *in, char out[PATH_MAX])
{
    const char *slash = strrchr(in, '/'), *name = slash ? slash + 1 : in;
    size_t n = strlen(in);
    int ext = n > 5 && !strcmp(in + n - 5, ".pseq");
    int len = r->into ? snprintf(out, PATH_MAX, "%s/%s", r->into, name)
                      : snprintf(out, PATH_MAX, "%.*s%s.pseq", (int)(ext ? n - 5 : n), in, r->suffix);
    if (len < 0 || len >= PATH_MAX) {
        cli_error("%s: the output's path is too long", in);
        return CLI_FAILED;
    }
    return CLI_OK;
}

int farm_jobs_batch(const farm_batch_request_t *r, const char *pseq, int cpus, pseq_farm_t *f)
{
    char dir[PATH_MAX], cpus_text[16];
    snprintf(dir, sizeof dir, "%s%spseq-farm-%s", r->into ? r->into : "", r->into ? "/" : "", r->command);
    snprintf(cpus_text, sizeof cpus_text, "%d", cpus);
    size_t stage;
    int rc = farm_begin(f, r->farm_dir ? r->farm_dir : dir, cpus);
    if (!rc && pseq_farm_add_stage(f, r->command, &stage))
        rc = CLI_FAILED;
    char **outs = path_table(r->input_count ? r->input_count : 1);
    const char **argv = calloc(r->option_count + 12, sizeof *argv);
    if (!rc && (!outs || !argv)) {
        cli_error("%s: out of memory", f->dir);
        rc = CLI_FAILED;
    }
    for (size_t i = 0; i < r->input_count && !rc; i++) {
        const char *in = r->inputs[i];
        pseq_reader_t *reader = NULL;
        /* each input a container that opens, each output a new name in a writable folder */
        if ((rc = open_input(in, 0, &reader)))
            break;
        pseq_reader_close(&reader);
        const char *const *ins = (const char *const *)r->inputs, *mine[] = { outs[i] };
        if ((rc = batch_output(r, in, outs[i])) || (rc = cli_check_output(outs[i], 1)) ||
            (rc = cli_check_distinct_all(ins, r->input_count, mine, 1)))
            break;
        for (size_t j = 0; j < i && !rc; j++)
            if (!strcmp(outs[j], outs[i])) {
                cli_error("%s: the output of both %s and %s", outs[i], r->inputs[j], in);
                rc = CLI_USAGE;
            }
        size_t k = 0;
        argv[k++] = pseq;
        argv[k++] = r->command;
        if (!strcmp(r->command, "assemble"))
            argv[k++] = "--threads", argv[k++] = cpus_text;
        for (size_t j = 0; j < r->option_count; j++)
            argv[k++] = r->options[j];
        argv[k++] = "-q";
        argv[k++] = "--force";
        argv[k++] = in;
        argv[k++] = outs[i];
        argv[k] = NULL;
        if (!rc)
            rc = add_task(f, stage, in, argv, &outs[i], 1, NULL, 0);
    }
    free(argv);
    free(outs);
    return rc;
}
