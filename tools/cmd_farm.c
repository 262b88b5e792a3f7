/* cmd_farm.c — `pseq farm render|assemble|convert`: the same work as the
 * single-machine commands, split into Slurm job arrays (issue 16). The
 * pieces are planned in farm_jobs.c; submitting, following and resubmitting
 * are libformat/farm/ (pseq_farm.h). This file parses and prints. */
#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "farm_jobs.h"

static const char usage[] =
    "usage: pseq farm render [OPTIONS] SCENE\n"
    "       pseq farm assemble [OPTIONS] SESSION... [-- ASSEMBLE-OPTIONS]\n"
    "       pseq farm convert [OPTIONS] IN... [-- CONVERT-OPTIONS]\n"
    "\n"
    "Run a render, or the assembly or conversion of many containers, on a Slurm\n"
    "cluster as a job array: writes the batch scripts, submits them with sbatch,\n"
    "prints the job ids and, with --wait, follows them. Every task runs the same\n"
    "pseq on inputs read in place from shared storage. Outputs appear only when\n"
    "complete, so running the command again submits only what is missing.\n"
    "\n"
    "render: one task per chunk of frames x band (pseq render --tile I/N), then a\n"
    "job that waits for all of them (afterok; a failed piece cancels it) and joins\n"
    "each frame's bands (pseq render --assemble N), bit-identical to pseq render.\n"
    "  -o, --output FILE.exr  output (default: the scene's \"output\")\n"
    "  --frames A-B           frames A..B (default: the scene's render.frames)\n"
    "  --tiles N              bands per frame (default 1: whole frames, no join)\n"
    "  --chunk K              frames per task (default 1)\n"
    "\n"
    "assemble, convert: one task per input, `pseq assemble|convert IN OUT` with the\n"
    "options after --; OUT is beside IN (IN minus .pseq, the suffix, .pseq) or\n"
    "--into a folder by IN's name.\n"
    "  --into DIR             outputs into DIR\n"
    "  --suffix S             beside each input (default -assembled, -converted)\n"
    "\n"
    "  --partition P          the Slurm partition (default: the cluster's default)\n"
    "  --cpus N               cores per task (sbatch --cpus-per-task; default 1)\n"
    "  --farm-dir DIR         scripts and logs (default: OUT.farm beside a render's\n"
    "                         output; pseq-farm-COMMAND in --into or here)\n"
    "  --dry-run              print the scripts of what is missing; submit nothing\n"
    "  --wait                 follow the jobs (tasks done/running/failed) and exit 1\n"
    "                         naming what is still missing\n"
    "  --retry N              resubmit missing pieces up to N times (implies --wait)\n"
    "  --poll SECONDS         seconds between squeue polls (default 2)\n"
    "  --pseq PATH            the pseq the tasks run (default: this one)\n"
    "  -q, --quiet            no progress\n"
    "\n"
    "Before anything is submitted: the controller must answer, the partition\n"
    "exist, the inputs parse, and no job of the same farm be queued or running.\n"
    "Other sbatch options come from its environment (SBATCH_TIMELIMIT, ...).\n";

typedef struct options {
    farm_render_request_t render;
    farm_batch_request_t batch;
    const char *partition, *farm_dir, *pseq;
    long long cpus, retry;
    double poll_s;
    int dry_run, wait, quiet;
} options_t;

enum { OPT_FRAMES = 256, OPT_TILES, OPT_CHUNK, OPT_INTO, OPT_SUFFIX, OPT_PARTITION, OPT_CPUS, OPT_FARM_DIR,
       OPT_DRY_RUN, OPT_WAIT, OPT_RETRY, OPT_POLL, OPT_PSEQ };

static const struct option long_options[] = {
    { "output", required_argument, NULL, 'o' },     { "frames", required_argument, NULL, OPT_FRAMES },
    { "tiles", required_argument, NULL, OPT_TILES }, { "chunk", required_argument, NULL, OPT_CHUNK },
    { "into", required_argument, NULL, OPT_INTO },   { "suffix", required_argument, NULL, OPT_SUFFIX },
    { "partition", required_argument, NULL, OPT_PARTITION },
    { "cpus", required_argument, NULL, OPT_CPUS },   { "farm-dir", required_argument, NULL, OPT_FARM_DIR },
    { "dry-run", no_argument, NULL, OPT_DRY_RUN },   { "wait", no_argument, NULL, OPT_WAIT },
    { "retry", required_argument, NULL, OPT_RETRY }, { "poll", required_argument, NULL, OPT_POLL },
    { "pseq", required_argument, NULL, OPT_PSEQ },   { "quiet", no_argument, NULL, 'q' },
    { "help", no_argument, NULL, 'h' },              { NULL, 0, NULL, 0 }
};

/* "A-B" (or "N") into first, last. */
static int parse_frames(const char *text, int64_t *first, int64_t *last)
{
    long long a, b;
    char tail;
    int n = sscanf(text, "%lld-%lld%c", &a, &b, &tail);
    if (n == 1 && strchr(text, '-') == NULL)
        b = a;
    else if (n != 2 || b < a)
        return cli_usage_error("--frames: expected A-B, got '%s'", text);
    *first = a, *last = b;
    return 0;
}

/* argv[0] is the subcommand; options end at "--", after which every word
 * goes to each task (assemble, convert). Returns 0, 1 for --help, or CLI_USAGE. */
static int parse_options(int argc, char **argv, int render, options_t *o)
{
    memset(o, 0, sizeof *o);
    o->render.tiles = o->render.chunk = o->cpus = 1;
    int end = argc;
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--")) {
            end = i;
            break;
        }
    opterr = 0;
    optind = 1;
    int c;
    while ((c = getopt_long(end, argv, ":o:qh", long_options, NULL)) != -1) {
        const char *v = optarg;
        int bad = 0;
        switch (c) {
        case 'h':
            fputs(usage, stdout);
            return 1;
        case 'q': o->quiet = 1; break;
        case 'o': o->render.output = v; break;
        case OPT_FRAMES:
            if (parse_frames(v, &o->render.first, &o->render.last))
                return CLI_USAGE;
            o->render.frames_given = 1;
            break;
        case OPT_TILES: bad = cli_parse_int(v, "--tiles", 1, 65536, &o->render.tiles); break;
        case OPT_CHUNK: bad = cli_parse_int(v, "--chunk", 1, 1 << 20, &o->render.chunk); break;
        case OPT_INTO: o->batch.into = v; break;
        case OPT_SUFFIX: o->batch.suffix = v; break;
        case OPT_PARTITION: o->partition = v; break;
        case OPT_CPUS: bad = cli_parse_int(v, "--cpus", 1, 4096, &o->cpus); break;
        case OPT_FARM_DIR: o->farm_dir = v; break;
        case OPT_DRY_RUN: o->dry_run = 1; break;
        case OPT_WAIT: o->wait = 1; break;
        case OPT_RETRY: bad = cli_parse_int(v, "--retry", 0, 100, &o->retry), o->wait = 1; break;
        case OPT_POLL: bad = cli_parse_double(v, "--poll", 0.05, 3600, &o->poll_s); break;
        case OPT_PSEQ: o->pseq = v; break;
        case ':': return cli_usage_error("%s needs a value", argv[optind - 1]);
        default: return cli_usage_error("unknown option '%s'", argv[optind - 1]);
        }
        if (bad)
            return CLI_USAGE;
    }
    int given = end - optind;
    if (render && end < argc)
        return cli_usage_error("render takes no task options after --: put them in the scene");
    if (render && given != 1)
        return cli_usage_error(given ? "one SCENE only" : "no SCENE given");
    if (!render && !given)
        return cli_usage_error("no input given");
    if (render && (o->batch.into || o->batch.suffix))
        return cli_usage_error("--into and --suffix are for assemble and convert");
    if (!render && (o->render.output || o->render.frames_given || o->render.tiles > 1 || o->render.chunk > 1))
        return cli_usage_error("-o, --frames, --tiles and --chunk are for render");
    o->render.scene = argv[optind];
    o->batch.inputs = argv + optind;
    o->batch.input_count = (size_t)given;
    o->batch.options = end < argc ? argv + end + 1 : NULL;
    o->batch.option_count = end < argc ? (size_t)(argc - end - 1) : 0;
    o->render.farm_dir = o->batch.farm_dir = o->farm_dir;
    return 0;
}

static void on_submitted(void *user, int attempt, const char *stage, const char *job_id, size_t tasks)
{
    const options_t *o = user;
    if (!o->quiet)
        printf("%s job %s: %s, %zu task%s\n", attempt > 1 ? "resubmitted" : "submitted", job_id, stage, tasks,
               tasks == 1 ? "" : "s");
    fflush(stdout);
}

static void on_progress(void *user, int attempt, const pseq_farm_counts_t *c)
{
    const options_t *o = user;
    if (!o->quiet)
        printf("attempt %d: %zu done, %zu running, %zu failed, %zu pending\n", attempt, c->done, c->running,
               c->failed, c->pending);
    fflush(stdout);
}

/* --dry-run: the scripts of what is still to do. */
static int print_scripts(const pseq_farm_t *f, uint8_t *todo[PSEQ_FARM_MAX_STAGES])
{
    for (size_t s = 0; s < f->stages; s++) {
        size_t n = 0;
        for (size_t i = 0; i < f->stage[s].count; i++)
            n += todo[s][i];
        if (!n)
            continue;
        char *script = pseq_farm_script(f, s, todo[s], s ? "<the job id of the stage before>" : "");
        if (!script) {
            cli_error("%s: out of memory", f->dir);
            return CLI_FAILED;
        }
        printf("# %s/%s.sbatch\n%s", f->dir, f->stage[s].name, script);
        free(script);
    }
    return CLI_OK;
}

/* One line per task still to do, with its log where it ran. */
static void report_missing(const pseq_farm_t *f, uint8_t *todo[PSEQ_FARM_MAX_STAGES], const pseq_farm_result_t *r)
{
    for (size_t s = 0; s < f->stages; s++)
        for (size_t i = 0; i < f->stage[s].count; i++) {
            if (!todo[s][i])
                continue;
            char log[PATH_MAX + 64] = "";
            if (r->last_job[s][0])
                pseq_farm_log_path(f, s, r->last_job[s], i, log, sizeof log);
            if (log[0] && access(log, F_OK) == 0)
                cli_error("%s: %s task failed; its log: %s", f->stage[s].task[i].label, f->stage[s].name, log);
            else
                cli_error("%s: %s task did not run (what it waits for failed, or it was cancelled)",
                          f->stage[s].task[i].label, f->stage[s].name);
        }
}

int cmd_farm(int argc, char **argv)
{
    const char *sub = argc > 1 ? argv[1] : "";
    int render = !strcmp(sub, "render");
    if (argc < 2 || cli_is_help(sub)) {
        fputs(usage, argc < 2 ? stderr : stdout);
        return argc < 2 ? CLI_USAGE : CLI_OK;
    }
    if (!render && strcmp(sub, "assemble") && strcmp(sub, "convert"))
        return cli_usage_error("'%s' is none of render, assemble, convert", sub);
    static char command[32];
    snprintf(command, sizeof command, "farm %s", sub);
    cli_command = command;
    options_t o;
    int rc = parse_options(argc - 1, argv + 1, render, &o);
    if (rc)
        return rc == 1 ? CLI_OK : rc;
    char self[PATH_MAX];
    ssize_t n = o.pseq ? 0 : readlink("/proc/self/exe", self, sizeof self - 1);
    if (!o.pseq && n <= 0) {
        cli_error("cannot tell where this pseq is (/proc/self/exe); name it with --pseq PATH");
        return CLI_FAILED;
    }
    if (!o.pseq)
        self[n] = 0;
    const char *pseq = o.pseq ? o.pseq : self;

    pseq_farm_t f;
    memset(&f, 0, sizeof f);
    o.batch.command = sub;
    if (!o.batch.suffix)
        o.batch.suffix = !strcmp(sub, "assemble") ? "-assembled" : "-converted";
    rc = render ? farm_jobs_render(&o.render, pseq, (int)o.cpus, &f) : farm_jobs_batch(&o.batch, pseq, (int)o.cpus, &f);
    if (rc) {
        pseq_farm_free(&f);
        return rc;
    }
    if (o.partition)
        snprintf(f.partition, sizeof f.partition, "%s", o.partition);
    uint8_t *todo[PSEQ_FARM_MAX_STAGES] = { 0 };
    for (size_t s = 0; s < f.stages && !rc; s++)
        if (!(todo[s] = calloc(f.stage[s].count ? f.stage[s].count : 1, 1))) {
            cli_error("%s: out of memory", f.dir);
            rc = CLI_FAILED;
        }
    if (!rc && o.dry_run) {
        if (!pseq_farm_todo(&f, todo))
            printf("nothing to do: every output is there\n");
        else
            rc = print_scripts(&f, todo);
    } else if (!rc) {
        pseq_farm_run_options_t ro = { o.wait, (int)o.retry, o.poll_s, on_submitted, on_progress, &o };
        pseq_farm_result_t result;
        char message[PSEQ_MESSAGE_SIZE];
        if (pseq_farm_run(&f, &ro, &result, message)) {
            cli_error("%s", message);
            rc = CLI_FAILED;
        } else if (!result.attempts) {
            if (!o.quiet)
                printf("nothing to do: every output is there\n");
        } else if (o.wait && result.missing) {
            pseq_farm_todo(&f, todo);
            report_missing(&f, todo, &result);
            cli_error("%zu of %zu pieces not done after %d attempt%s", result.missing,
                      f.stage[f.stages - 1].count, result.attempts, result.attempts == 1 ? "" : "s");
            rc = CLI_FAILED;
        } else if (o.wait && !o.quiet) {
            printf("done: every output is there (%zu tasks run in %d attempt%s)\n", result.submitted,
                   result.attempts, result.attempts == 1 ? "" : "s");
        }
    }
    for (size_t s = 0; s < f.stages; s++)
        free(todo[s]);
    pseq_farm_free(&f);
    return rc;
}
