/* cmd_render.c — `pseq render SCENE`: render a scene file (spec/scene.md)
 * lit by a probe volume through environment1D, to EXR and PNG. Tiles and
 * frame ranges split a job across machines and assemble bit-exactly into
 * the image a whole render gives (spec/scene.md §8). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "libformat/imageio/image_io.h"
#include "libformat/util/parallel.h"
#include "render/render_band.h"
#include "render/render_names.h"
#include "render/render_output.h"
#include "render/scene_file.h"

static const char usage[] =
    "usage: pseq render [OPTIONS] SCENE\n"
    "\n"
    "Render the scene file SCENE (spec/scene.md): synthetic objects lit by a\n"
    "probe volume through environment1D, in the light's mode (single,\n"
    "nearest, reprojected or depth), or a probe set through environment3D (lightfield,\n"
    "from pseq assemble --probe-set). Writes OUT.exr (float RGBA: radiance and\n"
    "coverage) and OUT.png (tone-mapped); animations write OUT.NNNN.exr/png.\n"
    "\n"
    "  -o, --output FILE.exr  output (default: the scene's \"output\")\n"
    "  --mode MODE            override the light's mode: single, nearest, reprojected,\n"
    "                         depth, lightfield\n"
    "  --samples N            samples per pixel (scene: render.samples)\n"
    "  --max-depth N          path vertices (scene: render.max_depth)\n"
    "  --seed N               random seed; output is the same for a seed\n"
    "  --threads N            threads (0: all processors)\n"
    "  --size WxH             override the camera's image size\n"
    "  --frames A-B           render frames A..B (scene: render.frames)\n"
    "  --frame N              render frame N only\n"
    "  --tile I/N             render band I (0..N-1) of N horizontal bands into\n"
    "                         OUT[.NNNN].tileI-of-N.exr (for a render farm)\n"
    "  --assemble N           join the N bands of each frame into OUT[.NNNN].exr/png;\n"
    "                         refuses bands that disagree in what they were rendered\n"
    "                         with (their EXR headers' pseq:* attributes) or lack them\n"
    "  --exposure EV          PNG exposure in stops (scene: render.exposure)\n"
    "  --tonemap T            PNG tone curve: clamp, reinhard, filmic\n"
    "  -q, --quiet            no progress or summary\n"
    CLI_LIMITS_USAGE
    "\n"
    "Errors name the scene file and key. Images appear only when complete.\n"
    "SOURCE_DATE_EPOCH (seconds) is the date in the EXR headers instead of now,\n"
    "so that renders of a scene are the same bytes. On a cluster: pseq farm render.\n";

typedef struct options {
    const char *scene, *output, *mode;
    long long samples, depth, seed, threads, width, height;
    int64_t first, last;
    int frames_given;
    long long tile, tiles, assemble;
    double exposure;
    int exposure_given, tonemap, quiet;
    cli_limits_t limits;
} options_t;

static int parse_range(const char *s, int64_t *a, int64_t *b)
{
    char *end;
    errno = 0;
    long long x = strtoll(s, &end, 10);
    if (end == s || errno)
        return -1;
    long long y = x;
    if (*end == '-' && end != s) {
        const char *t = end + 1;
        y = strtoll(t, &end, 10);
        if (end == t || errno)
            return -1;
    }
    if (*end || y < x)
        return -1;
    *a = x;
    *b = y;
    return 0;
}

static int parse_options(int argc, char **argv, options_t *o)
{
    memset(o, 0, sizeof *o);
    o->samples = o->depth = o->seed = o->threads = o->width = o->height = -1;
    o->tonemap = -1;
    enum {
        OPT_MODE = CLI_OPT_COMMAND, OPT_SAMPLES, OPT_MAX_DEPTH, OPT_SEED, OPT_THREADS, OPT_SIZE, OPT_FRAMES,
        OPT_FRAME, OPT_TILE, OPT_ASSEMBLE, OPT_EXPOSURE, OPT_TONEMAP
    };
    static const struct option options[] = {
        CLI_OPTION_HELP,
        { "output", required_argument, NULL, 'o' },
        { "quiet", no_argument, NULL, 'q' },
        { "mode", required_argument, NULL, OPT_MODE },
        { "samples", required_argument, NULL, OPT_SAMPLES },
        { "max-depth", required_argument, NULL, OPT_MAX_DEPTH },
        { "seed", required_argument, NULL, OPT_SEED },
        { "threads", required_argument, NULL, OPT_THREADS },
        { "size", required_argument, NULL, OPT_SIZE },
        { "frames", required_argument, NULL, OPT_FRAMES },
        { "frame", required_argument, NULL, OPT_FRAME },
        { "tile", required_argument, NULL, OPT_TILE },
        { "assemble", required_argument, NULL, OPT_ASSEMBLE },
        { "exposure", required_argument, NULL, OPT_EXPOSURE },
        { "tonemap", required_argument, NULL, OPT_TONEMAP },
        CLI_LIMITS_OPTIONS,
        CLI_OPTIONS_END
    };
    cli_options_t args = CLI_OPTIONS(argc, argv, options);
    int opt;
    while ((opt = cli_next_option(&args)) != -1) {
        const char *a = args.name, *v = args.value;
        int bad = 0;
        switch (opt) {
        case 'h':
            fputs(usage, stdout);
            return 1;
        case 'o': o->output = v; break;
        case OPT_MODE: {
            int m;
            if (strcmp(v, "lightfield") != 0 && pseq_env_mode_from_name(v, &m))
                return cli_usage_error("--mode: '%s' is none of single, nearest, reprojected, depth, lightfield", v);
            o->mode = v;
            break;
        }
        case OPT_SAMPLES: bad = cli_parse_int(v, "--samples", 1, 1 << 24, &o->samples); break;
        case OPT_MAX_DEPTH: bad = cli_parse_int(v, "--max-depth", 1, 1024, &o->depth); break;
        case OPT_SEED: bad = cli_parse_int(v, "--seed", 0, 1ll << 53, &o->seed); break;
        case OPT_THREADS: bad = cli_parse_int(v, "--threads", 0, 4096, &o->threads); break;
        case OPT_SIZE: {
            uint32_t w, h;
            if (!(bad = cli_parse_size(v, "--size", 1, 65536, &w, &h)))
                o->width = w, o->height = h;
            break;
        }
        case OPT_FRAMES:
        case OPT_FRAME:
            if (parse_range(v, &o->first, &o->last) || (opt == OPT_FRAME && o->first != o->last))
                return cli_usage_error("%s: expected %s, got '%s'", a, opt == OPT_FRAME ? "N" : "A-B", v);
            o->frames_given = 1;
            break;
        case OPT_TILE: {
            char *slash = strchr(v, '/');
            char ibuf[32];
            if (!slash)
                return cli_usage_error("--tile: expected I/N, got '%s'", v);
            snprintf(ibuf, sizeof ibuf, "%.*s", (int)(slash - v), v);
            bad = cli_parse_int(slash + 1, "--tile N", 1, 65536, &o->tiles) ||
                  cli_parse_int(ibuf, "--tile I", 0, o->tiles - 1, &o->tile);
            break;
        }
        case OPT_ASSEMBLE: bad = cli_parse_int(v, "--assemble", 1, 65536, &o->assemble); break;
        case OPT_EXPOSURE:
            bad = cli_parse_double(v, "--exposure", -100, 100, &o->exposure);
            o->exposure_given = 1;
            break;
        case OPT_TONEMAP:
            o->tonemap = !strcmp(v, "clamp") ? TONEMAP_CLAMP : !strcmp(v, "reinhard") ? TONEMAP_REINHARD
                                                              : !strcmp(v, "filmic")   ? TONEMAP_FILMIC
                                                                                        : -2;
            if (o->tonemap == -2)
                return cli_usage_error("--tonemap: '%s' is none of clamp, reinhard, filmic", v);
            break;
        case 'q': o->quiet = 1; break;
        case CLI_ARGUMENT:
            if (o->scene)
                return cli_usage_error("one SCENE only");
            o->scene = v;
            break;
        default: /* --max-memory, --yes; or cli_next_option's usage error */
            bad = cli_limits_option(opt, v, &o->limits) != 1;
        }
        if (bad)
            return CLI_USAGE;
    }
    if (!o->scene)
        return cli_usage_error("no SCENE given");
    if (o->tiles && o->assemble)
        return cli_usage_error("--tile and --assemble do not go together");
    return 0;
}

/* Rows of band i of n over height h: [i·h/n, (i+1)·h/n). */
static void band(uint32_t h, long long i, long long n, uint32_t *y0, uint32_t *y1)
{
    *y0 = (uint32_t)((uint64_t)h * (uint64_t)i / (uint64_t)n);
    *y1 = (uint32_t)((uint64_t)h * (uint64_t)(i + 1) / (uint64_t)n);
}

typedef struct progress_ctx {
    char label[64];
    int quiet;
} progress_ctx_t;

static void progress(void *user, uint64_t done, uint64_t total)
{
    progress_ctx_t *p = user;
    if (!p->quiet)
        cli_progress(p->label, done, total);
}

/* No output may be the scene or a file it reads (inputs are never modified). */
static int check_outputs(const scene_file_t *sf, const char *exr, const char *png)
{
    const char *outs[] = { exr, png && png[0] ? png : NULL }, *scene[] = { sf->path };
    int rc = cli_check_distinct_all(scene, 1, outs, 2);
    return rc ? rc : cli_check_distinct_all((const char *const *)sf->inputs, sf->input_count, outs, 2);
}

static int assemble_frame(const options_t *o, const scene_file_t *sf, const pseq_camera_desc_t *cam, const char *out,
                          int animated, int64_t frame)
{
    char exr[PATH_MAX], png[PATH_MAX], msg[512];
    render_frame_paths(out, animated, frame, 0, 0, exr, png);
    int distinct = check_outputs(sf, exr, png);
    for (long long i = 0; i < o->assemble && distinct == CLI_OK; i++) {
        char tile[PATH_MAX], unused[PATH_MAX];
        render_frame_paths(out, animated, frame, i, o->assemble, tile, unused);
        const char *tiles[] = { tile }, *outs[] = { exr, png };
        distinct = cli_check_distinct_all(tiles, 1, outs, 2);
    }
    if (distinct != CLI_OK)
        return distinct;
    cli_remove_stale_temps(exr);
    cli_remove_stale_temps(png);
    uint32_t w = cam->width, h = cam->height;
    float *rgba = malloc(sizeof *rgba * 4 * (size_t)w * h);
    if (!rgba) {
        cli_error("%s: out of memory", exr);
        return CLI_FAILED;
    }
    /* Each band must be of this frame, size and band count, and rendered
     * as the first band was (render_band.h). */
    band_meta_t first, want;
    char first_path[PATH_MAX];
    for (long long i = 0; i < o->assemble; i++) {
        char tile[PATH_MAX], unused[PATH_MAX];
        render_frame_paths(out, animated, frame, i, o->assemble, tile, unused);
        uint32_t y0, y1;
        band(h, i, o->assemble, &y0, &y1);
        pseq_raster_t img;
        band_meta_t got;
        band_meta_names(&got);
        if (pseq_raster_read_attributes(tile, 0, 65536, &img, got.attribute, BAND_ATTRIBUTES, msg)) {
            cli_error("%s", msg);
            free(rgba);
            return CLI_FAILED;
        }
        band_meta_fill(&want, sf, frame, w, h, i, o->assemble);
        if (band_meta_check(&got, tile, &want, i ? &first : NULL, first_path, msg)) {
            cli_error("%s", msg);
            pseq_raster_free(&img);
            free(rgba);
            return CLI_FAILED;
        }
        if (!i) {
            first = got;
            snprintf(first_path, sizeof first_path, "%s", tile);
        }
        if (img.width != w || img.height != y1 - y0 || img.channels != 4) {
            cli_error("%s: %ux%u with %u channels, but band %lld of %lld of a %ux%u render is %ux%u RGBA", tile,
                      img.width, img.height, img.channels, i, o->assemble, w, h, w, y1 - y0);
            pseq_raster_free(&img);
            free(rgba);
            return CLI_FAILED;
        }
        memcpy(rgba + 4 * (size_t)y0 * w, img.pixels, sizeof *rgba * 4 * (size_t)w * (y1 - y0));
        pseq_raster_free(&img);
    }
    int rc = CLI_OK;
    if (write_render(exr, png, rgba, w, h, sf->exposure, sf->tonemap, NULL, 0, msg)) {
        cli_error("%s", msg);
        rc = CLI_FAILED;
    } else if (!o->quiet) {
        printf("%s, %s: assembled from %lld bands\n", exr, png, o->assemble);
    }
    free(rgba);
    return rc;
}

/* The pre-flight estimate of rendering `frames` frames of `rows` rows:
 * per pixel the RGBA floats rendered into, the image library's copy of
 * them for the EXR and, for the PNG, the tone-mapped floats and bytes; the
 * files hold float RGBA and 8-bit RGB, uncompressed at most. */
static pseq_estimate_t render_estimate(uint32_t width, uint32_t rows, int64_t frames, int png, const char *out)
{
    double pixels = (double)width * rows;
    pseq_estimate_t e = { pixels * (2 * 4 * sizeof(float) + (png ? 3 * sizeof(float) + 3 : 0)),
                          pixels * (4 * sizeof(float) + (png ? 3 : 0)) * (double)frames, out };
    return e;
}

int cmd_render(int argc, char **argv)
{
    options_t o;
    int rc = parse_options(argc, argv, &o);
    if (rc)
        return rc == 1 ? CLI_OK : rc;
    scene_file_t sf;
    char msg[512];
    if (scene_file_load(o.scene, o.mode, &sf, msg)) {
        cli_error("%s", msg);
        return CLI_FAILED;
    }
    rc = CLI_OK;
    const char *out = o.output ? o.output : sf.output;
    if (!out[0]) {
        cli_error("%s: output: not given (add \"output\" to the scene or use -o FILE.exr)", o.scene);
        rc = CLI_USAGE;
        goto done;
    }
    /* OUT[.NNNN].exr and .png go beside OUT; render replaces its images. */
    if (cli_check_output(out, 1)) {
        rc = CLI_FAILED;
        goto done;
    }
    pseq_camera_desc_t cam;
    {
        /* overrides */
        pseq_render_options_t *ro = &sf.render;
        if (o.samples > 0)
            ro->samples = (uint32_t)o.samples;
        if (o.depth > 0)
            ro->max_depth = (uint32_t)o.depth;
        if (o.seed >= 0)
            ro->seed = (uint64_t)o.seed;
        if (o.threads >= 0)
            ro->threads = (int)o.threads;
        if (ro->threads == 0)
            ro->threads = pseq_cpu_count();
        if (o.exposure_given)
            sf.exposure = o.exposure;
        if (o.tonemap >= 0)
            sf.tonemap = o.tonemap;
    }
    cam = sf.camera;
    if (o.width > 0) {
        cam.width = (uint32_t)o.width;
        cam.height = (uint32_t)o.height;
        pseq_render_scene_set_camera(sf.scene, &cam);
    }
    int animated = sf.frame_last > sf.frame_first;
    int64_t first = o.frames_given ? o.first : sf.frame_first, last = o.frames_given ? o.last : sf.frame_last;
    if (o.frames_given && (first < sf.frame_first || last > sf.frame_last)) {
        cli_error("%s: --frames %lld-%lld: the scene's render.frames are %lld-%lld", o.scene, (long long)first,
                  (long long)last, (long long)sf.frame_first, (long long)sf.frame_last);
        rc = CLI_USAGE;
        goto done;
    }
    {
        uint32_t rows = cam.height;
        if (o.tiles)
            rows = (uint32_t)((cam.height + (uint64_t)o.tiles - 1) / (uint64_t)o.tiles);
        pseq_estimate_t e = render_estimate(cam.width, rows, last - first + 1, !o.tiles, out);
        if (o.assemble)
            e.memory_bytes += (double)cam.width * cam.height * 4 * sizeof(float);
        if ((rc = cli_preflight(&o.limits, &e)))
            goto done;
    }
    if (o.assemble) {
        for (int64_t f = first; f <= last && !rc; f++)
            rc = assemble_frame(&o, &sf, &cam, out, animated, f);
        goto done;
    }
    if (!pseq_env_volume_is_mapped(sf.volume) && !o.quiet)
        cli_warn("%s: the probe volume is compressed: decoded into memory instead of mapped", o.scene);
    int stale_said = 0;
    for (int64_t f = first; f <= last && !rc; f++) {
        pseq_env1d_t *e = NULL;
        pseq_env_light_t *l = NULL;
        char exr[PATH_MAX], png[PATH_MAX];
        render_frame_paths(out, animated, f, o.tile, o.tiles, exr, png);
        if ((rc = check_outputs(&sf, exr, png)) != CLI_OK)
            break;
        cli_remove_stale_temps(exr);
        if (png[0])
            cli_remove_stale_temps(png);
        if (scene_file_frame_light(&sf, f, sf.render.threads, &e, &l, msg)) {
            cli_error("%s", msg);
            rc = CLI_FAILED;
            break;
        }
        /* stale tables are never used (spec/environment1d.md §7.3): say so once */
        if (pseq_env_light_origin(l) == PSEQ_ENV_LIGHT_REBUILT && !o.quiet && !stale_said++)
            cli_warn("%s: the light tables stored with its volume are for another volume or other light options: "
                     "built anew (pseq convert --light-tables stores new ones)", o.scene);
        pseq_render_options_t ro = sf.render;
        uint32_t y0 = 0, y1 = cam.height;
        if (o.tiles) {
            band(cam.height, o.tile, o.tiles, &y0, &y1);
            ro.x0 = 0, ro.x1 = cam.width, ro.y0 = y0, ro.y1 = y1;
            if (y1 == y0) {
                cli_error("--tile %lld/%lld: the band is empty for %u rows", o.tile, o.tiles, cam.height);
                rc = CLI_USAGE;
            }
        }
        progress_ctx_t pc;
        snprintf(pc.label, sizeof pc.label, "frame %lld", (long long)f);
        pc.quiet = o.quiet;
        ro.progress = progress;
        ro.progress_user = &pc;
        float *rgba = rc ? NULL : malloc(sizeof *rgba * 4 * (size_t)cam.width * (y1 - y0));
        if (!rc && !rgba) {
            cli_error("%s: out of memory for a %ux%u image", o.scene, cam.width, y1 - y0);
            rc = CLI_FAILED;
        }
        if (!rc) {
            band_meta_t meta; /* a band says what it was rendered with, for --assemble */
            band_meta_fill(&meta, &sf, f, cam.width, cam.height, o.tile, o.tiles);
            pseq_result_t r = pseq_render_frame(sf.scene, f, pseq_env_light_get(l), &ro, rgba);
            if (!o.quiet)
                cli_progress_done();
            if (r) {
                cli_error("%s: frame %lld: %s", o.scene, (long long)f, pseq_strerror(r));
                rc = CLI_FAILED;
            } else if (write_render(exr, png[0] ? png : NULL, rgba, cam.width, y1 - y0, sf.exposure, sf.tonemap,
                                    o.tiles ? meta.attribute : NULL, o.tiles ? BAND_ATTRIBUTES : 0, msg)) {
                cli_error("%s", msg);
                rc = CLI_FAILED;
            } else if (!o.quiet) {
                printf("%s%s%s: frame %lld, %ux%u, %u samples, %s light\n", exr, png[0] ? ", " : "", png,
                       (long long)f, cam.width, y1 - y0, ro.samples, sf.lightfield ? "lightfield" : pseq_env_mode_name(sf.light.mode));
            }
        }
        free(rgba);
        pseq_env_light_free(&l);
        pseq_env1d_destroy(&e);
    }
done:
    scene_file_free(&sf);
    return rc;
}
