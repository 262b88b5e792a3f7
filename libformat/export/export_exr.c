/* export_exr.c — `pseq export exr`: listed probes to OpenEXR files, one
 * per probe or one multi-part file (pseq_export.h). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "probe_remap.h"
#include "pseq_export.h"
#include "pseq_mapping.h"
#include "pseq_pixel.h"


/* What one probe becomes: its header as written and whether it is resampled. */
struct target {
    pseq_probe_t header; /* mapping, width, height, channels as written */
    int remap;           /* resample (mapping, size or pixel centres change) */
};

static void target_of(const pseq_export_exr_options_t *o, const pseq_probe_t *p, struct target *t)
{
    t->header = *p;
    t->header.pixels = NULL;
    uint32_t m = o->mapping ? o->mapping : p->mapping;
    uint32_t w = o->width, h = o->height;
    if (!w || !h) {
        if (m == p->mapping) {
            w = p->width;
            h = p->height;
        } else if (m == PSEQ_MAP_LATLONG) {
            w = 2 * p->height;
            h = p->height;
        } else {
            w = h = p->height;
        }
    }
    t->header.mapping = m;
    t->header.camera = probe_remap_camera(p, m);
    t->header.width = w;
    t->header.height = h;
    t->remap = m != p->mapping || w != p->width || h != p->height || (o->sample_border && m == PSEQ_MAP_LATLONG);
}

/* A part name that tells probes apart: frame, camera, ground truth, and a
 * counter when those repeat (volume slices may share a source frame). */
static void part_name(const pseq_probe_t *p, size_t index, int repeat, char *out, size_t n)
{
    int k = snprintf(out, n, "frame-%lld", (long long)p->frame);
    if (p->camera != PSEQ_NO_CAMERA && k > 0 && (size_t)k < n)
        k += snprintf(out + k, n - (size_t)k, "-camera-%u", p->camera);
    if ((p->flags & PSEQ_PROBE_GROUND_TRUTH) && k > 0 && (size_t)k < n)
        k += snprintf(out + k, n - (size_t)k, "-truth");
    if (repeat && k > 0 && (size_t)k < n)
        snprintf(out + k, n - (size_t)k, "-%zu", index);
}

/* Pixels of one probe ready for the EXR writer: either the probe's own
 * half/float plane, or floats in `scratch` (decoded and/or resampled). */
static pseq_result_t prepare(pseq_reader_t *r, const pseq_export_exr_options_t *o, const pseq_probe_t *p,
                             const struct target *t, float *decoded, float *scratch, const void **pixels,
                             uint32_t *type)
{
    if (!t->remap && (p->pixel_type == PSEQ_PIXEL_HALF || p->pixel_type == PSEQ_PIXEL_FLOAT)) {
        *pixels = p->pixels;
        *type = p->pixel_type;
        return PSEQ_OK;
    }
    pseq_result_t rc = pseq_probe_pixels_float(p, decoded);
    if (rc)
        return rc;
    *type = PSEQ_PIXEL_FLOAT;
    if (!t->remap) {
        *pixels = decoded;
        return PSEQ_OK;
    }
    pseq_sphere_view_t view;
    if (p->mapping == PSEQ_MAP_SPHERE_VIEW && (rc = pseq_probe_sphere_view(r, p, &view)))
        return rc;
    rc = probe_remap(p, decoded, p->mapping == PSEQ_MAP_SPHERE_VIEW ? &view : NULL, &t->header, o->sample_border,
                     scratch);
    *pixels = scratch;
    return rc;
}

struct run {
    pseq_reader_t *r;
    const pseq_probe_list_t *list;
    const pseq_export_exr_options_t *o;
    struct target *targets;
    char **names;        /* output files (numbered) or part names (multipart) */
    float *decoded, *scratch;
    char *message;
};

static pseq_result_t fail(struct run *run, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static pseq_result_t fail(struct run *run, pseq_result_t code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(run->message, PSEQ_MESSAGE_SIZE, fmt, ap);
    va_end(ap);
    return code;
}

static pseq_result_t write_pixels(struct run *run, pseq_probe_loader_t *loader, pseq_exr_writer_t *w, size_t i,
                                  size_t part)
{
    pseq_probe_t p;
    pseq_result_t rc = pseq_probe_loader_get(loader, &run->list->items[i], &p);
    if (rc)
        return fail(run, rc, "%s: %s", pseq_reader_path(run->r), pseq_reader_message(run->r));
    const void *pixels;
    uint32_t type;
    if ((rc = prepare(run->r, run->o, &p, &run->targets[i], run->decoded, run->scratch, &pixels, &type)))
        return fail(run, rc, "%s: probe of frame %lld: %s", pseq_reader_path(run->r), (long long)p.frame,
                    p.mapping == PSEQ_MAP_SPHERE_VIEW && rc != PSEQ_ERR_OUT_OF_MEMORY
                        ? "no calibration of its camera says how it maps (its view of the sphere)"
                        : pseq_strerror(rc));
    if ((rc = pseq_exr_write_part(w, part, pixels, type)))
        return fail(run, rc, "%s", pseq_exr_message(w));
    if (run->o->progress)
        run->o->progress(run->o->progress_user, i + 1, run->list->count);
    return PSEQ_OK;
}

static pseq_result_t write_numbered(struct run *run)
{
    pseq_probe_loader_t loader = PSEQ_PROBE_LOADER(run->r);
    pseq_result_t rc = PSEQ_OK;
    for (size_t i = 0; i < run->list->count && !rc; i++) {
        pseq_exr_writer_t *w = NULL;
        rc = pseq_exr_open(&w, run->names[i], &run->targets[i].header, NULL, 1, &run->o->exr);
        if (rc)
            fail(run, rc, "%s", pseq_exr_message(w));
        if (!rc)
            rc = write_pixels(run, &loader, w, i, 0);
        if (!rc && (rc = pseq_exr_finish(w)))
            fail(run, rc, "%s", pseq_exr_message(w));
        pseq_exr_close(&w);
    }
    pseq_probe_loader_release(&loader);
    return rc;
}

static pseq_result_t write_multipart(struct run *run)
{
    size_t n = run->list->count;
    pseq_probe_t *headers = malloc(n * sizeof *headers);
    if (!headers)
        return fail(run, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for %zu part headers", n);
    for (size_t i = 0; i < n; i++)
        headers[i] = run->targets[i].header;
    pseq_exr_writer_t *w = NULL;
    pseq_result_t rc = pseq_exr_open(&w, run->o->output, headers, (const char *const *)run->names, n, &run->o->exr);
    free(headers);
    if (rc) {
        fail(run, rc, "%s", pseq_exr_message(w));
        pseq_exr_close(&w);
        return rc;
    }
    pseq_probe_loader_t loader = PSEQ_PROBE_LOADER(run->r);
    for (size_t i = 0; i < n && !rc; i++)
        rc = write_pixels(run, &loader, w, i, i);
    pseq_probe_loader_release(&loader);
    if (!rc && (rc = pseq_exr_finish(w)))
        fail(run, rc, "%s", pseq_exr_message(w));
    pseq_exr_close(&w);
    return rc;
}

/* Names of every output (numbered) or part (multipart), checked before any
 * pixel is written: no two probes may land in one file, and existing files
 * are not replaced unless asked. */
static pseq_result_t make_names(struct run *run)
{
    const pseq_export_exr_options_t *o = run->o;
    size_t n = run->list->count;
    int slots = pseq_output_pattern_slots(o->output);
    if (!o->multipart && n > 1 && slots != 1)
        return fail(run, PSEQ_ERR_INVALID_ARGUMENT,
                    "%s: %zu probes need a pattern with one frame-number slot (%%04d or ####) or --multipart",
                    o->output, n);
    if (slots < 0)
        return fail(run, PSEQ_ERR_INVALID_ARGUMENT, "%s: not a usable output pattern (one %%d or #### at most)",
                    o->output);
    for (size_t i = 0; i < n; i++) {
        char name[4096];
        const pseq_probe_t *p = &run->targets[i].header;
        if (o->multipart) {
            part_name(p, i, 0, name, sizeof name);
        } else if (slots == 1) {
            if (pseq_output_name(o->output, p->frame, name, sizeof name))
                return fail(run, PSEQ_ERR_INVALID_ARGUMENT, "%s: output name too long", o->output);
        } else {
            snprintf(name, sizeof name, "%s", o->output);
        }
        run->names[i] = strdup(name);
        if (!run->names[i])
            return fail(run, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for output names");
    }
    /* Repeats: parts get a counter; files are an error (the list is small
     * enough for a quadratic check to be nothing next to writing images). */
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++)
            if (strcmp(run->names[i], run->names[j]) == 0) {
                if (!o->multipart)
                    return fail(run, PSEQ_ERR_INVALID_ARGUMENT,
                                "%s: two chosen probes (frame %lld) would be written to it; choose a camera or "
                                "use --multipart",
                                run->names[i], (long long)run->targets[i].header.frame);
                char name[4096];
                part_name(&run->targets[j].header, j, 1, name, sizeof name);
                free(run->names[j]);
                if (!(run->names[j] = strdup(name)))
                    return fail(run, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for part names");
            }
    struct stat st;
    if (!(o->exr.flags & PSEQ_EXR_OVERWRITE))
        for (size_t i = 0; i < (o->multipart ? 1 : n); i++) {
            const char *file = o->multipart ? o->output : run->names[i];
            if (stat(file, &st) == 0)
                return fail(run, PSEQ_ERR_EXISTS, "%s: exists (not overwriting it; --force replaces it)", file);
        }
    return PSEQ_OK;
}

pseq_result_t pseq_export_exr(pseq_reader_t *r, const pseq_probe_list_t *list, const pseq_export_exr_options_t *o,
                              char message[PSEQ_MESSAGE_SIZE])
{
    message[0] = 0;
    struct run run = { .r = r, .list = list, .o = o, .message = message };
    if (!o || o->size != sizeof *o || !o->output || !list || list->count == 0)
        return fail(&run, PSEQ_ERR_INVALID_ARGUMENT, "export exr: nothing to export or bad options");
    if (o->mapping && !pseq_mapping_name(o->mapping))
        return fail(&run, PSEQ_ERR_UNSUPPORTED, "unknown mapping %u", o->mapping);
    size_t n = list->count, largest_in = 0, largest_out = 0;
    double output_bytes = 0;
    run.targets = calloc(n, sizeof *run.targets);
    run.names = calloc(n, sizeof *run.names);
    pseq_result_t rc = PSEQ_OK;
    if (!run.targets || !run.names)
        rc = fail(&run, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for %zu probes", n);
    for (size_t i = 0; i < n && !rc; i++) {
        const pseq_probe_t *p = &list->items[i].header;
        target_of(o, p, &run.targets[i]);
        if (run.targets[i].remap && run.targets[i].header.mapping == PSEQ_MAP_SPHERE_VIEW) {
            rc = fail(&run, PSEQ_ERR_UNSUPPORTED,
                      "%s: probe of frame %lld is camera %u's own view of the mirror sphere: it is exported as it "
                      "is, or into another mapping (--mapping), not resized", pseq_reader_path(r),
                      (long long)p->frame, p->camera);
            break;
        }
        size_t in = (size_t)p->width * p->height * p->channels;
        size_t out = (size_t)run.targets[i].header.width * run.targets[i].header.height * p->channels;
        largest_in = in > largest_in ? in : largest_in;
        largest_out = out > largest_out ? out : largest_out;
        output_bytes += (double)out * pseq_pixel_bytes(o->exr.pixel_type, 1, 1);
    }
    /* Pre-flight: the decoded and resampled floats of the largest probe and
     * the writer's copy in the file's type; the files uncompressed. */
    pseq_estimate_t estimate = { ((double)largest_in + 2.0 * largest_out) * sizeof(float), output_bytes, o->output };
    if (!rc && o->preflight && o->preflight(o->preflight_user, &estimate, message, PSEQ_MESSAGE_SIZE))
        rc = PSEQ_ERR_LIMIT;
    if (!rc)
        rc = make_names(&run);
    if (!rc) {
        run.decoded = malloc(largest_in * sizeof(float));
        run.scratch = malloc(largest_out * sizeof(float));
        if (!run.decoded || !run.scratch)
            rc = fail(&run, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for a probe of %zu values", largest_in);
    }
    if (!rc)
        rc = o->multipart ? write_multipart(&run) : write_numbered(&run);
    for (size_t i = 0; run.names && i < n; i++)
        free(run.names[i]);
    free(run.names);
    free(run.targets);
    free(run.decoded);
    free(run.scratch);
    return rc;
}
