/* assemble.c — the assembly pipeline (see assemble.h): plan from tracking,
 * stream frames in volume order through worker threads, write probes and
 * the volume, replace the output only when complete.
 *
 * Threads: one parallel-for over the frames of the plan, taken in plan
 * order (pseq_parallel_for_dynamic, `threads` threads, the caller's among
 * them). Each thread assembles a frame (decode, Eq. 3, first-stage table,
 * hole fill, rotation into the world frame, pixel encoding) into one of a
 * ring of slots, then, if no other thread is writing, becomes the writer
 * and writes every slot that is next in plan order: each probe as a
 * record, and its slice into the volume record reserved before the first
 * frame. The ring has 2·threads slots, which is what bounds memory; a frame
 * waits for its slot only when the ring is full, and the frame the writer
 * waits for is always being assembled, so the loop cannot stall.
 *
 * Every stage streams its data from memory once (a frame's tables and
 * planes are far larger than the caches), so the stages avoid passes: the
 * world-frame probe is rendered a chunk of texels at a time into a buffer
 * that stays in cache, and clamped and encoded from there. */
#include "assemble.h"

#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "assemble_epoch.h"
#include "assemble_inputs.h"
#include "libformat/util/parallel.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "pseq_pixel.h"
#include "world_map.h"
#include "libformat/util/utc_time.h"

/* Rolling correction is worth its cost once the rig turns by more than a
 * twentieth of an output texel during a frame. */
#define ROLLING_THRESHOLD_TEXELS 0.05

/* Output texels rendered per step into a worker's buffer (48 KiB of floats:
 * it stays in the L1/L2 cache until encoded). */
#define RENDER_CHUNK 4096

enum { SLOT_FREE = 0, SLOT_BUSY = 1, SLOT_READY = 2 };

typedef struct slot {
    int state;
    size_t item;
    void *encoded;  /* pixel_type bytes */
    int rolling;
    uint64_t clamped; /* values over the half-float range */
    pseq_hdr_stats_t stats;
} slot_t;

typedef struct pipeline pipeline_t;

typedef struct worker {
    pipeline_t *p;
    pseq_reader_t *reader;
    float *planes[3];
    size_t plane_floats;
    float *interleaved;
    size_t interleaved_floats;
    float *cube_rgb;
    float rendered[3 * RENDER_CHUNK]; /* one chunk of the world-frame probe */
    void *decode;          /* reused buffer for compressed frames */
    size_t decode_capacity;
} worker_t;

struct pipeline {
    const pseq_assemble_options_t *opt;
    const char *in_path;
    const asm_inputs_t *in;
    const pseq_path_plan_t *plan;
    const pseq_world_map_t *map;
    asm_epoch_cache_t cache;
    double rolling_threshold_rad;
    size_t items;
    size_t out_texels, encoded_bytes;
    pthread_mutex_t lock;
    pthread_cond_t cond;
    size_t consumed; /* items the writer has written */
    int writing;     /* a thread is the writer (write_ready) */
    int failed;
    pseq_result_t rc;
    char message[PSEQ_MESSAGE_SIZE];
    slot_t *slots;
    size_t slot_count;
    worker_t *workers; /* [threads]: each thread's reader and buffers */
    int threads;
    uint64_t hole_texels;
    /* The writer's state, used by one thread at a time (write_ready). */
    pseq_writer_t *out;
    const pseq_path_point_t *points;
    pseq_assemble_report_t *rep;
    float *acc, *probe;    /* a merged slice's sum, and one probe decoded */
    void *acc_encoded;     /* the merged slice encoded */
    size_t slice;          /* the slice of the item being written */
};

/* The first failure stops the loop; called with p->lock held. */
static void pipeline_fail_locked(pipeline_t *p, pseq_result_t rc, const char *message)
{
    if (!p->failed) {
        p->failed = 1;
        p->rc = rc;
        snprintf(p->message, sizeof p->message, "%s", message);
    }
    pthread_cond_broadcast(&p->cond);
}

static void pipeline_fail(pipeline_t *p, pseq_result_t rc, const char *message)
{
    pthread_mutex_lock(&p->lock);
    pipeline_fail_locked(p, rc, message);
    pthread_mutex_unlock(&p->lock);
}

static const char *reader_why(pseq_reader_t *r, pseq_result_t rc)
{
    const char *m = pseq_reader_message(r);
    return m && *m ? m : pseq_strerror(rc);
}

static float *grow(float **buf, size_t *cap, size_t want)
{
    if (*cap >= want)
        return *buf;
    float *n = realloc(*buf, want * sizeof *n);
    if (!n)
        return NULL;
    *buf = n;
    *cap = want;
    return n;
}

/* Record `rec` as a payload: mapped in place when uncompressed, otherwise
 * decoded into the worker's own buffer, reused frame after frame (no
 * allocation, and no page faults, per frame). */
static pseq_result_t load_reusing(worker_t *w, size_t rec, pseq_payload_t *pl)
{
    pseq_record_info_t info;
    pseq_result_t rc = pseq_reader_info(w->reader, rec, &info);
    if (rc || info.codec == PSEQ_CODEC_NONE)
        return rc ? rc : pseq_reader_load(w->reader, rec, pl);
    if (info.raw_size > SIZE_MAX / 2)
        return PSEQ_ERR_LIMIT;
    if (w->decode_capacity < info.raw_size) {
        free(w->decode);
        size_t cap = ((size_t)info.raw_size + 63) & ~(size_t)63;
        w->decode = aligned_alloc(64, cap);
        w->decode_capacity = w->decode ? cap : 0;
        if (!w->decode)
            return PSEQ_ERR_OUT_OF_MEMORY;
    }
    if ((rc = pseq_reader_read(w->reader, rec, w->decode, w->decode_capacity)))
        return rc;
    pl->data = w->decode;
    pl->size = (size_t)info.raw_size;
    pl->owned = NULL;
    return PSEQ_OK;
}

/* Eq. 3 (or Eq. 2 / Debevec–Malik from stacks) for channel c of frame f:
 * with `shared`, the plane feeds every channel (a mono rig) and is computed
 * whole, otherwise Eq. 3 only where channel c's table reads it. */
static pseq_result_t radiance_plane(worker_t *w, const asm_frame_t *f, asm_epoch_t *e, int c, int shared, float *plane,
                                    pseq_hdr_stats_t *stats, char *msg)
{
    pipeline_t *p = w->p;
    const pseq_shading_t *sh = &e->shading[c];
    int method = p->opt->method;
    size_t rec = method == PSEQ_HDR_EQ3 ? f->raw[c] : f->stack[c];
    pseq_payload_t pl;
    pseq_result_t rc = load_reusing(w, rec, &pl);
    if (rc) {
        snprintf(msg, PSEQ_MESSAGE_SIZE, "frame %lld: %s camera: %s", (long long)f->frame,
                 asm_channel_name(c), reader_why(w->reader, rc));
        return rc;
    }
    char why[256];
    if (method == PSEQ_HDR_EQ3) {
        pseq_raw_frame_t raw;
        if ((rc = pseq_parse_raw_frame(&pl, &raw))) {
            snprintf(why, sizeof why, "raw frame record %zu: %s", rec, pseq_strerror(rc));
        } else if ((rc = pseq_shading_check_frame(sh, &raw, why))) {
        } else if (fabs(raw.row_time_us - p->in->row_time_us[c]) > 1e-9 * fabs(p->in->row_time_us[c]) + 1e-12) {
            snprintf(why, sizeof why, "row time %g µs differs from the camera's %g µs", raw.row_time_us,
                     p->in->row_time_us[c]);
            rc = PSEQ_ERR_CORRUPT;
        } else if (!shared && e->cube.ch[c].span && e->cube.ch[c].rows == raw.height) {
            pseq_hdr_eq3_spans(sh, &raw, e->cube.ch[c].span, plane, stats);
        } else {
            pseq_hdr_eq3_rows(sh, &raw, 0, raw.height, plane, stats);
        }
    } else {
        pseq_exposure_stack_t st;
        if ((rc = pseq_parse_exposure_stack(&pl, &st))) {
            snprintf(why, sizeof why, "exposure stack record %zu: %s", rec, pseq_strerror(rc));
        } else if (st.width != sh->width || st.height != sh->height || st.exposure_count > sh->exposure_count) {
            snprintf(why, sizeof why, "exposure stack is %ux%u×%u, its calibration %ux%u×%u", st.width, st.height,
                     st.exposure_count, sh->width, sh->height, sh->exposure_count);
            rc = PSEQ_ERR_CORRUPT;
        } else if (method == PSEQ_HDR_EQ2) {
            pseq_hdr_eq2_rows(sh, &st, 0, st.height, plane, stats);
        } else {
            pseq_hdr_debevec_rows(sh, &st, 0, st.height, plane, stats);
        }
    }
    pseq_payload_release(w->reader, &pl);
    if (rc)
        snprintf(msg, PSEQ_MESSAGE_SIZE, "frame %lld: %s camera: %s", (long long)f->frame,
                 asm_channel_name(c), why);
    return rc;
}

/* An imported probe's pixels as three float planes. */
static pseq_result_t probe_planes(worker_t *w, const asm_frame_t *f, const pseq_probe_t *pr, char *msg)
{
    size_t n = (size_t)pr->width * pr->height;
    if (!grow(&w->interleaved, &w->interleaved_floats, n * pr->channels) || !grow(&w->planes[0], &w->plane_floats, 3 * n))
        return PSEQ_ERR_OUT_OF_MEMORY;
    w->planes[1] = w->planes[0] + n;
    w->planes[2] = w->planes[0] + 2 * n;
    pseq_result_t rc = pseq_pixels_decode(pr->pixel_type, pr->channels, pr->pixels, n, w->interleaved);
    if (rc) {
        snprintf(msg, PSEQ_MESSAGE_SIZE, "frame %lld: imported probe: pixels do not decode (%s)",
                 (long long)f->frame, pseq_strerror(rc));
        return rc;
    }
    for (int c = 0; c < 3; c++) {
        uint32_t from = pr->channels >= 3 ? (uint32_t)c : 0;
        for (size_t i = 0; i < n; i++)
            w->planes[c][i] = w->interleaved[i * pr->channels + from];
    }
    return PSEQ_OK;
}

/* Half floats end at 65504: larger radiance would become infinite. Clamp it
 * and count, so the user learns to choose float (or other units). */
PSEQ_VECTOR_KERNEL
static uint64_t clamp_to_half(float *v, size_t n)
{
    const float top = 65504.0f;
    uint64_t clamped = 0;
    for (size_t i = 0; i < n; i++)
        if (v[i] > top) {
            v[i] = top;
            clamped++;
        }
    return clamped;
}

static pseq_result_t assemble_item(worker_t *w, size_t item, slot_t *slot, char *msg)
{
    pipeline_t *p = w->p;
    const asm_frame_t *f = &p->in->frames[p->plan->order[item]];
    pseq_payload_t probe_payload = { 0 };
    pseq_probe_t probe;
    int imported = f->probe != ASM_NO_RECORD;
    pseq_result_t rc = PSEQ_OK;
    if (imported) {
        if ((rc = pseq_reader_load(w->reader, f->probe, &probe_payload)) ||
            (rc = pseq_parse_probe(&probe_payload, &probe))) {
            snprintf(msg, PSEQ_MESSAGE_SIZE, "frame %lld: imported probe record %zu: %s", (long long)f->frame,
                     f->probe, reader_why(w->reader, rc));
            pseq_payload_release(w->reader, &probe_payload);
            return rc;
        }
        if (probe.mapping != PSEQ_MAP_LATLONG && probe.mapping != PSEQ_MAP_OCTAHEDRAL &&
            probe.mapping != PSEQ_MAP_ANGULAR && probe.mapping != PSEQ_MAP_MIRROR_BALL &&
            probe.mapping != PSEQ_MAP_SPHERE_VIEW) {
            pseq_payload_release(w->reader, &probe_payload);
            snprintf(msg, PSEQ_MESSAGE_SIZE, "frame %lld: imported probe in unknown mapping %u",
                     (long long)f->frame, probe.mapping);
            return PSEQ_ERR_UNSUPPORTED;
        }
    }
    asm_epoch_t *e;
    if ((rc = asm_epoch_acquire(&p->cache, f, imported ? &probe : NULL, &e, msg))) {
        pseq_payload_release(w->reader, &probe_payload);
        return rc;
    }
    memset(&slot->stats, 0, sizeof slot->stats);
    slot->clamped = 0;
    if (imported) {
        rc = probe_planes(w, f, &probe, msg);
        pseq_payload_release(w->reader, &probe_payload);
    } else {
        size_t need = 0;
        for (int c = 0; c < 3; c++)
            need += (size_t)e->shading[c].width * e->shading[c].height;
        if (!grow(&w->planes[0], &w->plane_floats, need)) {
            rc = PSEQ_ERR_OUT_OF_MEMORY;
        } else {
            float *at = w->planes[0];
            int same_as_first[3] = { 0, 0, 0 };
            for (int c = 1; c < 3; c++)
                same_as_first[c] = f->raw[c] == f->raw[0] && f->cal[c] == f->cal[0] && f->stack[c] == f->stack[0];
            int mono = same_as_first[1] || same_as_first[2];
            for (int c = 0; c < 3 && !rc; c++) {
                if (same_as_first[c]) { /* a mono rig: one camera feeds every channel */
                    w->planes[c] = w->planes[0];
                    continue;
                }
                w->planes[c] = at;
                at += (size_t)e->shading[c].width * e->shading[c].height;
                rc = radiance_plane(w, f, e, c, c == 0 && mono, w->planes[c], &slot->stats, msg);
            }
        }
    }
    if (!rc) {
        const float *planes[3] = { w->planes[0], w->planes[1], w->planes[2] };
        pseq_rig_cube_apply(&e->cube, planes, 0, e->cube.texels, w->cube_rgb);
        if (!p->opt->no_fill)
            pseq_rig_cube_fill(&e->cube, w->cube_rgb);
        pseq_frame_motion_t motion;
        pseq_frame_motion_from_poses(f->q_first, f->pose.orientation, f->q_last, f->first_row, f->ref_row,
                                     f->last_row, f->row_time_us,
                                     p->opt->no_rolling ? INFINITY : p->rolling_threshold_rad, &motion);
        slot->rolling = motion.rolling && e->cube.row;
        size_t texel_bytes = pseq_pixel_bytes(p->opt->pixel_type, 3, 1);
        for (size_t t = 0; t < p->out_texels && !rc; t += RENDER_CHUNK) {
            size_t n = p->out_texels - t < RENDER_CHUNK ? p->out_texels - t : RENDER_CHUNK;
            pseq_world_map_render(p->map, &e->cube, w->cube_rgb, &motion, t, t + n, w->rendered);
            if (p->opt->pixel_type == PSEQ_PIXEL_HALF)
                slot->clamped += clamp_to_half(w->rendered, 3 * n);
            rc = pseq_pixels_encode(p->opt->pixel_type, 3, w->rendered, n, (uint8_t *)slot->encoded + t * texel_bytes);
        }
        if (rc)
            snprintf(msg, PSEQ_MESSAGE_SIZE, "frame %lld: encoding pixels: %s", (long long)f->frame,
                     pseq_strerror(rc));
    } else if (rc == PSEQ_ERR_OUT_OF_MEMORY && !*msg) {
        snprintf(msg, PSEQ_MESSAGE_SIZE, "frame %lld: out of memory", (long long)f->frame);
    }
    pthread_mutex_lock(&p->lock);
    p->hole_texels = e->cube.ch[p->in->reference].hole_count;
    pthread_mutex_unlock(&p->lock);
    asm_epoch_release(&p->cache, e);
    return rc;
}

static void write_ready(pipeline_t *p);

/* The loop's body (pseq_parallel_for_dynamic): frames [begin, end) of the
 * plan on thread `thread`, each assembled into its slot of the ring and then
 * handed to the writer. */
static void assemble_items(void *arg, size_t begin, size_t end, int thread)
{
    pipeline_t *p = arg;
    worker_t *w = &p->workers[thread];
    char msg[PSEQ_MESSAGE_SIZE];
    for (size_t item = begin; item < end; item++) {
        slot_t *slot = &p->slots[item % p->slot_count];
        pthread_mutex_lock(&p->lock);
        /* The slot is this item's once the item S places earlier is
         * written; waiting on the slot alone would let a later item take it. */
        while (!p->failed && !(item < p->consumed + p->slot_count && slot->state == SLOT_FREE))
            pthread_cond_wait(&p->cond, &p->lock);
        int failed = p->failed;
        if (!failed) {
            slot->state = SLOT_BUSY;
            slot->item = item;
        }
        pthread_mutex_unlock(&p->lock);
        if (failed)
            return;
        msg[0] = 0;
        pseq_result_t rc = assemble_item(w, item, slot, msg);
        if (rc) {
            pipeline_fail(p, rc, msg);
            return;
        }
        pthread_mutex_lock(&p->lock);
        slot->state = SLOT_READY;
        pthread_cond_broadcast(&p->cond);
        pthread_mutex_unlock(&p->lock);
        write_ready(p);
    }
}

/* ---- output ---- */

static void default_size(uint32_t mapping, double radius_px, uint32_t *w, uint32_t *h)
{
    /* As many texels as the sphere has pixels: π·R² for 4π steradians. */
    double texels = PSEQ_PI * radius_px * radius_px;
    if (mapping == PSEQ_MAP_LATLONG) {
        uint32_t hh = (uint32_t)lround(sqrt(texels / 2));
        *h = hh < 8 ? 8 : hh;
        *w = 2 * *h;
    } else {
        uint32_t s = (uint32_t)lround(sqrt(texels));
        s += s & 1;
        *w = *h = s < 8 ? 8 : s;
    }
}

/* The volume's record, reserved in the output before the first frame: its
 * slices are filled in plan order as the frames come (write_items), after
 * the probes written meanwhile, so no slice is ever copied again. */
static pseq_result_t reserve_volume(pseq_writer_t *w, const pipeline_t *p, const pseq_axis_t *axis,
                                    const pseq_path_point_t *points)
{
    const pseq_path_plan_t *plan = p->plan;
    pseq_volume_entry_t *entries = calloc(plan->slice_count, sizeof *entries);
    if (!entries)
        return PSEQ_ERR_OUT_OF_MEMORY;
    for (size_t s = 0; s < plan->slice_count; s++) {
        const pseq_slice_t *sl = &plan->slices[s];
        const pseq_path_point_t *rep = &points[sl->representative];
        entries[s].z = sl->z;
        entries[s].frame = rep->frame;
        memcpy(entries[s].position, sl->position, sizeof entries[s].position);
        memcpy(entries[s].orientation, rep->orientation, sizeof entries[s].orientation);
    }
    pseq_volume_t v;
    memset(&v, 0, sizeof v);
    v.mapping = p->map->mapping;
    v.width = p->map->width;
    v.height = p->map->height;
    v.channels = 3;
    v.pixel_type = p->opt->pixel_type;
    v.count = (uint32_t)plan->slice_count;
    memcpy(v.axis_origin, axis->origin, sizeof v.axis_origin);
    memcpy(v.axis_direction, axis->direction, sizeof v.axis_direction);
    /* The renderer's viewpoint offset needs how the probes were seen: the
     * reference camera's sphere view of the first frame. */
    const asm_frame_t *f0 = &p->in->frames[plan->slices[0].representative];
    int c = p->in->reference;
    if (f0->cal[c] >= 0)
        v.sphere = p->in->cals[f0->cal[c]].sphere;
    v.entries = entries;
    pseq_result_t rc = p->opt->probe_set ? pseq_write_probe_set_reserve(w, &v) : pseq_write_volume_reserve(w, &v);
    free(entries);
    return rc;
}

static pseq_result_t write_provenance(pseq_writer_t *w, const pipeline_t *p, const pseq_assemble_report_t *rep)
{
    char options[512], axis[256], when[64], counts[128];
    const pseq_assemble_options_t *o = p->opt;
    static const char *methods[] = { "eq3", "eq2", "debevec" };
    snprintf(options, sizeof options,
             "mapping=%s size=%ux%u pixel=%s method=%s fill=%s rolling=%s duplicates=%s merge_m=%.9g threads=%d",
             pseq_mapping_name(rep->mapping), rep->width, rep->height, pseq_pixel_type_name(rep->pixel_type),
             methods[o->method], o->no_fill ? "no" : "yes", o->no_rolling ? "no" : "yes",
             o->duplicates == PSEQ_DUPLICATES_BEST ? "best" : "average", rep->merge_m, p->threads);
    snprintf(axis, sizeof axis, "origin=%.9g,%.9g,%.9g direction=%.9g,%.9g,%.9g extent_m=%.9g rms_deviation_m=%.9g",
             rep->axis.origin[0], rep->axis.origin[1], rep->axis.origin[2], rep->axis.direction[0],
             rep->axis.direction[1], rep->axis.direction[2], rep->axis.extent_m, rep->axis.rms_deviation_m);
    snprintf(counts, sizeof counts, "frames=%llu slices=%llu saturated_pixels=%llu",
             (unsigned long long)rep->frames, (unsigned long long)rep->slices, (unsigned long long)rep->saturated);
    pseq_utc_now(when);
    pseq_kv_t kv[] = {
        { "tool", "pseq assemble" },
        { "version", pseq_version_string() },
        { "command", o->command ? o->command : "pseq assemble" },
        { "options", options },
        { "inputs", p->in_path },
        { "axis", axis },
        { "result", counts },
        { "time", when },
        { "input_digests", NULL }, /* provenance revision 2 (spec/format.md §6.1) */
    };
    char *digests = NULL;
    pseq_result_t rc = pseq_input_digests(&p->in_path, 1, &digests);
    kv[sizeof kv / sizeof kv[0] - 1].value = digests;
    if (!rc)
        rc = pseq_write_provenance(w, kv, sizeof kv / sizeof kv[0]);
    free(digests);
    return rc;
}

/* ---- the whole run ---- */

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    if (strcmp(a, b) == 0)
        return 1;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

static void warn(const pseq_assemble_options_t *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void warn(const pseq_assemble_options_t *o, const char *fmt, ...)
{
    if (!o->warn)
        return;
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    o->warn(o->user, buf);
}

/* Item k, the next in plan order, from its slot: its probe record, and its
 * share of its slice of the volume's reserved record. */
static pseq_result_t write_item(pipeline_t *p, size_t k, const slot_t *slot, char *msg)
{
    const pseq_path_plan_t *plan = p->plan;
    const pseq_assemble_options_t *o = p->opt;
    pseq_assemble_report_t *rep = p->rep;
    pseq_writer_t *w = p->out;
    size_t pi = plan->order[k];
    const asm_frame_t *f = &p->in->frames[pi];
    rep->saturated += slot->stats.saturated;
    rep->bad_exponents += slot->stats.bad_exponents;
    rep->rolling_frames += slot->rolling != 0;
    rep->clamped += slot->clamped;
    if (slot->stats.bad_exponents) {
        snprintf(msg, PSEQ_MESSAGE_SIZE, "frame %lld: %llu exponents name no exposure (damaged frame; "
                                                  "pseq verify finds it)",
                 (long long)f->frame, (unsigned long long)slot->stats.bad_exponents);
        return PSEQ_ERR_CORRUPT;
    }
    pseq_result_t rc = PSEQ_OK;
    if (!o->no_probes) {
        pseq_probe_t pr;
        memset(&pr, 0, sizeof pr);
        pr.frame = f->frame;
        pr.time_us = llround(f->t_ref_us);
        pr.camera = PSEQ_NO_CAMERA;
        pr.mapping = p->map->mapping;
        pr.width = p->map->width;
        pr.height = p->map->height;
        pr.channels = 3;
        pr.pixel_type = o->pixel_type;
        pr.flags = PSEQ_PROBE_ASSEMBLED;
        memcpy(pr.position, f->pose.position, sizeof pr.position);
        pr.orientation[0] = 1; /* pixels are in world directions */
        pr.axis_z = plan->z[pi];
        pr.pixels = slot->encoded;
        if ((rc = pseq_write_probe(w, &pr))) {
            snprintf(msg, PSEQ_MESSAGE_SIZE, "%s", pseq_writer_message(w));
            return rc;
        }
    }
    /* Probes within the merge distance become one slice: the weighted mean
     * of their pixels as stored (decoded), so a slice is what its probes
     * read back as. The slice this probe belongs to (plan order is slice
     * order): */
    while (k >= plan->slices[p->slice].first + plan->slices[p->slice].count)
        p->slice++;
    const pseq_slice_t *sl = &plan->slices[p->slice];
    if (sl->count == 1) {
        rc = pseq_writer_fill(w, slot->encoded, p->encoded_bytes);
    } else {
        float wgt = (float)pseq_path_weight(plan, p->points, o->duplicates, sl, pi);
        if (k == sl->first)
            memset(p->acc, 0, p->out_texels * 3 * sizeof *p->acc);
        rc = pseq_pixels_decode(o->pixel_type, 3, slot->encoded, p->out_texels, p->probe);
        for (size_t i = 0; i < 3 * p->out_texels && !rc; i++)
            p->acc[i] += wgt * p->probe[i];
        if (!rc && k + 1 == sl->first + sl->count) {
            rc = pseq_pixels_encode(o->pixel_type, 3, p->acc, p->out_texels, p->acc_encoded);
            if (!rc)
                rc = pseq_writer_fill(w, p->acc_encoded, p->encoded_bytes);
        }
    }
    if (rc && *pseq_writer_message(w))
        snprintf(msg, PSEQ_MESSAGE_SIZE, "%s", pseq_writer_message(w));
    rep->frames++;
    return rc;
}

/* The writer's side of the ring: unless another thread is the writer, this
 * one becomes it and writes every slot that is next in plan order, freeing
 * each for the frame S places later. A slot made ready meanwhile is seen by
 * the writer's next look, under the lock, so none is left behind. */
static void write_ready(pipeline_t *p)
{
    char msg[PSEQ_MESSAGE_SIZE];
    pthread_mutex_lock(&p->lock);
    if (p->writing) {
        pthread_mutex_unlock(&p->lock);
        return;
    }
    p->writing = 1;
    for (;;) {
        size_t k = p->consumed;
        slot_t *slot = &p->slots[k % p->slot_count];
        if (p->failed || k == p->items || !(slot->state == SLOT_READY && slot->item == k))
            break;
        pthread_mutex_unlock(&p->lock);
        msg[0] = 0;
        pseq_result_t rc = write_item(p, k, slot, msg);
        pthread_mutex_lock(&p->lock);
        if (rc) {
            pipeline_fail_locked(p, rc, *msg ? msg : pseq_strerror(rc));
            break;
        }
        slot->state = SLOT_FREE;
        p->consumed = k + 1;
        pthread_cond_broadcast(&p->cond);
        if (p->opt->progress) {
            pthread_mutex_unlock(&p->lock);
            p->opt->progress(p->opt->user, k + 1, p->items);
            pthread_mutex_lock(&p->lock);
        }
    }
    p->writing = 0;
    pthread_mutex_unlock(&p->lock);
}

/* The pre-flight estimate (pseq_estimate_t): per output texel, the map's
 * directions and the writer's accumulator and probe (3 floats each) and the
 * ring of encoded results (two per thread); per thread a cube of
 * PSEQ_CUBE_STRIDE floats per texel; per cached epoch its tables, about four
 * taps (index and weight) per cube texel and channel. The cube's face has
 * (π/2)/texel texels, the texel about √(4π/texels) wide. The output holds
 * the input's records, the volume's slices and a probe per frame. */
static void assemble_estimate(const char *in_path, const char *dest, const pseq_assemble_options_t *o,
                              const asm_inputs_t *in, size_t slices, pseq_estimate_t *e)
{
    double texels = (double)o->width * o->height;
    double encoded = (double)pseq_pixel_bytes(o->pixel_type, 3, 1) * texels;
    double face = fmin(4096, ceil((PSEQ_PI / 2) / sqrt(4 * PSEQ_PI / texels))) + 2;
    double cube = 6 * face * face;
    e->memory_bytes = texels * 3 * sizeof(float) * 3 + encoded * 2 * o->threads +
                      cube * PSEQ_CUBE_STRIDE * sizeof(float) * o->threads +
                      cube * 3 * 4 * (sizeof(uint32_t) + sizeof(float)) * ASM_EPOCH_CACHE;
    struct stat st;
    double input = stat(in_path, &st) == 0 ? (double)st.st_size : 0;
    e->output_bytes = input + encoded * ((double)slices + (o->no_probes ? 0 : (double)in->frame_count));
    e->output = dest;
}

static pseq_result_t run(pipeline_t *p, pseq_writer_t *w, const pseq_path_point_t *points,
                         pseq_assemble_report_t *rep, char *msg)
{
    p->slot_count = 2 * (size_t)p->threads;
    p->slots = calloc(p->slot_count, sizeof *p->slots);
    p->workers = calloc((size_t)p->threads, sizeof *p->workers);
    p->acc = malloc(p->out_texels * 3 * sizeof *p->acc);
    p->probe = malloc(p->out_texels * 3 * sizeof *p->probe);
    p->acc_encoded = malloc(p->encoded_bytes);
    if (!p->slots || !p->workers || !p->acc || !p->probe || !p->acc_encoded)
        return PSEQ_ERR_OUT_OF_MEMORY;
    for (size_t k = 0; k < p->slot_count; k++) {
        p->slots[k].encoded = malloc(p->encoded_bytes);
        if (!p->slots[k].encoded)
            return PSEQ_ERR_OUT_OF_MEMORY;
    }
    /* Every epoch's cube has this size (pseq_rig_cube_rgb_floats: whole slices). */
    size_t cube_texels = 6 * (size_t)(p->cache.cube_size + 2) * (p->cache.cube_size + 2);
    cube_texels = (cube_texels + PSEQ_CUBE_SLICE - 1) / PSEQ_CUBE_SLICE * PSEQ_CUBE_SLICE;
    pseq_result_t rc = PSEQ_OK;
    for (int t = 0; t < p->threads && !rc; t++) {
        worker_t *wk = &p->workers[t];
        wk->p = p;
        wk->cube_rgb = calloc(cube_texels * PSEQ_CUBE_STRIDE, sizeof(float));
        if (!wk->cube_rgb)
            rc = PSEQ_ERR_OUT_OF_MEMORY;
        else if ((rc = pseq_reader_open(&wk->reader, p->in_path, NULL, 0)))
            snprintf(msg, PSEQ_MESSAGE_SIZE, "%s", reader_why(wk->reader, rc));
    }
    if (rc)
        return rc;
    p->out = w;
    p->points = points;
    p->rep = rep;
    double t0 = now_s();
    pseq_parallel_for_dynamic(p->threads, p->items, 1, assemble_items, p);
    rep->frame_seconds = now_s() - t0;
    if (p->failed) {
        snprintf(msg, PSEQ_MESSAGE_SIZE, "%s", p->message);
        return p->rc;
    }
    return PSEQ_OK;
}

static void pipeline_free(pipeline_t *p)
{
    if (p->workers)
        for (int t = 0; t < p->threads; t++) {
            worker_t *wk = &p->workers[t];
            pseq_reader_close(&wk->reader);
            free(wk->planes[0]);
            free(wk->interleaved);
            free(wk->cube_rgb);
            free(wk->decode);
        }
    if (p->slots)
        for (size_t k = 0; k < p->slot_count; k++) {
            free(p->slots[k].encoded);
        }
    free(p->workers);
    free(p->slots);
    free(p->acc);
    free(p->probe);
    free(p->acc_encoded);
}

pseq_result_t pseq_assemble(const char *in_path, const char *out_path, const pseq_assemble_options_t *options,
                            pseq_assemble_report_t *report, char message[PSEQ_MESSAGE_SIZE])
{
    double start = now_s();
    pseq_assemble_report_t local;
    pseq_assemble_report_t *rep = report ? report : &local;
    memset(rep, 0, sizeof *rep);
    message[0] = 0;
    pseq_assemble_options_t o = *options;
    if (!o.mapping)
        o.mapping = PSEQ_MAP_LATLONG;
    if (!o.pixel_type)
        o.pixel_type = PSEQ_PIXEL_HALF;
    o.threads = pseq_thread_count(o.threads);
    if (!(o.warn_deviation > 0))
        o.warn_deviation = 0.05;
    if ((o.mapping != PSEQ_MAP_LATLONG && o.mapping != PSEQ_MAP_OCTAHEDRAL) ||
        (o.pixel_type != PSEQ_PIXEL_HALF && o.pixel_type != PSEQ_PIXEL_FLOAT) || o.method < PSEQ_HDR_EQ3 ||
        o.method > PSEQ_HDR_DEBEVEC) {
        snprintf(message, PSEQ_MESSAGE_SIZE, "options: the volume needs latlong or octahedral, half or float");
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
    int in_place = !out_path || same_file(in_path, out_path);
    const char *dest = in_place ? in_path : out_path;
    if (!in_place && !o.overwrite && access(out_path, F_OK) == 0) {
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s: exists (not replacing it; --force to)", out_path);
        return PSEQ_ERR_EXISTS;
    }

    pseq_reader_t *r = NULL;
    pseq_writer_t *w = NULL;
    asm_inputs_t in;
    memset(&in, 0, sizeof in);
    pseq_path_plan_t plan;
    memset(&plan, 0, sizeof plan);
    pseq_world_map_t map;
    memset(&map, 0, sizeof map);
    pseq_path_point_t *points = NULL;
    pipeline_t p;
    memset(&p, 0, sizeof p);
    pthread_mutex_init(&p.lock, NULL);
    pthread_cond_init(&p.cond, NULL);
    int cache_ready = 0;
    char why[512] = "";

    pseq_result_t rc = pseq_reader_open(&r, in_path, NULL, 0);
    if (rc) {
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s: %s", in_path, reader_why(r, rc));
        goto done;
    }
    if ((rc = asm_inputs_gather(r, o.method, &in, why))) {
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s: %s", in_path, why);
        goto done;
    }

    /* Output size from the first frame's sphere (or imported image). */
    if (!o.width || !o.height) {
        const asm_frame_t *f = &in.frames[0];
        double radius = 0;
        if (f->cal[in.reference] >= 0)
            radius = in.cals[f->cal[in.reference]].sphere.radius_px;
        if (f->probe != ASM_NO_RECORD && !(radius > 0)) {
            pseq_probe_t pr;
            pseq_payload_t pl;
            if (pseq_reader_load(r, f->probe, &pl) == PSEQ_OK) {
                if (pseq_parse_probe(&pl, &pr) == PSEQ_OK)
                    radius = pr.mapping == PSEQ_MAP_LATLONG ? sqrt(pr.width * (double)pr.height / PSEQ_PI)
                                                            : 0.5 * fmin(pr.width, pr.height);
                pseq_payload_release(r, &pl);
            }
        }
        default_size(o.mapping, radius > 0 ? radius : 128, &o.width, &o.height);
    }
    /* The path: axis, positions, order (section 4.2). */
    points = calloc(in.frame_count, sizeof *points);
    if (!points) {
        rc = PSEQ_ERR_OUT_OF_MEMORY;
        goto done;
    }
    for (size_t k = 0; k < in.frame_count; k++) {
        const asm_frame_t *f = &in.frames[k];
        points[k].frame = f->frame;
        points[k].time_us = f->t_ref_us;
        memcpy(points[k].position, f->pose.position, sizeof points[k].position);
        memcpy(points[k].orientation, f->pose.orientation, sizeof points[k].orientation);
        points[k].quality = f->pose.quality;
    }
    /* A probe set keeps every frame (passes may meet the same z) and
     * assumes no line, so only the 1D volume warns about the path's shape. */
    if ((rc = pseq_path_fit_axis(points, in.frame_count, &rep->axis)) ||
        (rc = o.probe_set ? pseq_path_plan_each(points, in.frame_count, &rep->axis, &plan)
                          : pseq_path_plan(points, in.frame_count, &rep->axis, o.merge_m, o.duplicates, &plan)))
        goto done;
    rep->merge_m = plan.merge_m;
    rep->slices = plan.slice_count;
    if (o.probe_set)
        ; /* no principal axis required */
    else if (rep->axis.degenerate && in.frame_count > 1)
        warn(&o, "%s: the probes never move: the volume has one slice", in_path);
    else if (pseq_axis_is_poor(&rep->axis, o.warn_deviation))
        warn(&o, "%s: the path is far from a line: RMS deviation %.3f m (max %.3f m) over %.3f m; the 1D volume "
                 "assumes probes on the axis",
             in_path, rep->axis.rms_deviation_m, rep->axis.max_deviation_m, rep->axis.extent_m);

    pseq_estimate_t estimate;
    assemble_estimate(in_path, dest, &o, &in, plan.slice_count, &estimate);
    if (o.preflight && o.preflight(o.preflight_user, &estimate, message, PSEQ_MESSAGE_SIZE)) {
        rc = PSEQ_ERR_LIMIT;
        goto done;
    }
    if ((rc = pseq_world_map_init(&map, o.mapping, o.width, o.height))) {
        snprintf(message, PSEQ_MESSAGE_SIZE, "out of memory for a %ux%u map", o.width, o.height);
        goto done;
    }
    double texel = pseq_world_map_texel_angle(&map);
    rep->mapping = o.mapping;
    rep->width = o.width;
    rep->height = o.height;
    rep->pixel_type = o.pixel_type;
    rep->cube_size = pseq_rig_cube_size_for(texel);

    /* Output: every input record but earlier assembly output, then ours. */
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.codec = (uint8_t)(o.probe_codec == PSEQ_CODEC_ZSTD ? PSEQ_CODEC_ZSTD : PSEQ_CODEC_NONE);
    wo.flags = (in_place || o.overwrite) ? PSEQ_WRITE_OVERWRITE : 0;
    wo.sync = o.sync_never ? PSEQ_SYNC_NEVER : PSEQ_SYNC_AT_CLOSE;
    if ((rc = pseq_writer_open(&w, dest, NULL, &wo))) {
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s", *pseq_writer_message(w) ? pseq_writer_message(w) : pseq_strerror(rc));
        goto done;
    }
    size_t count = pseq_reader_count(r);
    for (size_t i = 0; i < count; i++) {
        pseq_record_info_t info;
        pseq_reader_info(r, i, &info);
        if (asm_superseded(&info, r, i))
            continue;
        if ((rc = pseq_writer_copy(w, r, i))) {
            snprintf(message, PSEQ_MESSAGE_SIZE, "%s: copying record %zu: %s", in_path, i,
                     *pseq_writer_message(w) ? pseq_writer_message(w) : pseq_strerror(rc));
            goto done;
        }
        rep->copied++;
    }
    p.opt = &o;
    p.in_path = in_path;
    p.in = &in;
    p.plan = &plan;
    p.map = &map;
    p.items = in.frame_count;
    p.out_texels = (size_t)o.width * o.height;
    p.encoded_bytes = pseq_pixel_bytes(o.pixel_type, 3, p.out_texels);
    p.threads = o.threads;
    p.rolling_threshold_rad = ROLLING_THRESHOLD_TEXELS * texel;
    if ((rc = asm_epoch_cache_init(&p.cache, in_path, &in, rep->cube_size, o.threads, why))) {
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s: %s", in_path, why);
        goto done;
    }
    cache_ready = 1;
    why[0] = 0;
    if ((rc = reserve_volume(w, &p, &rep->axis, points))) {
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s: the volume: %s", dest,
                 *pseq_writer_message(w) ? pseq_writer_message(w) : pseq_strerror(rc));
        goto done;
    }
    if ((rc = run(&p, w, points, rep, why))) {
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s: %s", in_path, *why ? why : pseq_strerror(rc));
        goto done;
    }
    rep->hole_texels = p.hole_texels;
    rep->table_seconds = p.cache.build_seconds;
    for (int k = 0; k < ASM_EPOCH_CACHE; k++)
        if (p.cache.slots[k].valid && p.cache.slots[k].cube.taps > rep->taps)
            rep->taps = p.cache.slots[k].cube.taps;
    if ((rc = pseq_writer_fill_end(w)) || (rc = write_provenance(w, &p, rep)) || (rc = pseq_writer_finish(w))) {
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s: %s", dest,
                 *pseq_writer_message(w) ? pseq_writer_message(w) : pseq_strerror(rc));
        goto done;
    }
    if (rep->clamped)
        warn(&o, "%s: %llu values exceeded the half-float range and were clamped to 65504; use --pixel float", in_path,
             (unsigned long long)rep->clamped);
    if (rep->saturated)
        warn(&o, "%s: %llu pixels were saturated in every exposure; their radiance is a lower bound", in_path,
             (unsigned long long)rep->saturated);

done:
    /* Closing an unfinished writer removes its .partial: a failed run leaves
     * the output (or the input it would replace) as it was. */
    pseq_writer_close(&w);
    if (cache_ready)
        asm_epoch_cache_free(&p.cache);
    pipeline_free(&p);
    pthread_mutex_destroy(&p.lock);
    pthread_cond_destroy(&p.cond);
    pseq_world_map_free(&map);
    pseq_path_plan_free(&plan);
    free(points);
    asm_inputs_free(&in);
    pseq_reader_close(&r);
    rep->seconds = now_s() - start;
    if (rc && !*message)
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s: %s", in_path, pseq_strerror(rc));
    return rc;
}
