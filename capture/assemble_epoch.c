/* assemble_epoch.c — the cache of per-calibration tables (see
 * assemble_epoch.h). */
#include "assemble_epoch.h"

#include <stdio.h>
#include <string.h>
#include <time.h>

#include "pseq_mapping.h"

pseq_result_t asm_epoch_cache_init(asm_epoch_cache_t *c, const char *path, const asm_inputs_t *in,
                                   uint32_t cube_size, int threads, char message[512])
{
    memset(c, 0, sizeof *c);
    pthread_mutex_init(&c->lock, NULL);
    pthread_cond_init(&c->changed, NULL);
    c->inputs = in;
    c->cube_size = cube_size;
    c->threads = threads;
    pseq_result_t rc = pseq_reader_open(&c->reader, path, NULL, 0);
    if (rc)
        snprintf(message, 512, "%s", *pseq_reader_message(c->reader) ? pseq_reader_message(c->reader) : pseq_strerror(rc));
    return rc;
}

static void epoch_clear(asm_epoch_cache_t *c, asm_epoch_t *e)
{
    for (int k = 0; k < 3; k++) {
        pseq_shading_free(&e->shading[k]);
        int shared = 0;
        for (int j = 0; j < k; j++)
            shared |= e->payload[j].data == e->payload[k].data;
        if (!shared && e->payload[k].data)
            pseq_payload_release(c->reader, &e->payload[k]);
    }
    pseq_rig_cube_free(&e->cube);
    memset(e, 0, sizeof *e);
}

void asm_epoch_cache_free(asm_epoch_cache_t *c)
{
    for (int k = 0; k < ASM_EPOCH_CACHE; k++)
        if (c->slots[k].valid)
            epoch_clear(c, &c->slots[k]);
    pseq_reader_close(&c->reader);
    pthread_mutex_destroy(&c->lock);
    pthread_cond_destroy(&c->changed);
}

static int same_key(const asm_epoch_t *e, const int key[3], const uint32_t probe_key[3])
{
    for (int k = 0; k < 3; k++)
        if (e->key[k] != key[k] || e->probe_key[k] != probe_key[k])
            return 0;
    return 1;
}

/* Calibration records for a raw frame: shading and the sphere sources. */
static pseq_result_t build_raw(asm_epoch_cache_t *c, asm_epoch_t *e, const asm_frame_t *f, char *message)
{
    const asm_inputs_t *in = c->inputs;
    for (int k = 0; k < 3; k++) {
        const asm_calibration_t *ac = &in->cals[f->cal[k]];
        int shared = -1;
        for (int j = 0; j < k; j++)
            if (f->cal[j] == f->cal[k])
                shared = j;
        if (shared >= 0) {
            e->payload[k] = e->payload[shared];
            e->cal[k] = e->cal[shared];
        } else {
            pseq_result_t rc = pseq_reader_load(c->reader, ac->record, &e->payload[k]);
            if (!rc)
                rc = pseq_parse_calibration(&e->payload[k], &e->cal[k]);
            if (rc) {
                snprintf(message, 512, "frame %lld: %s camera: calibration record %zu: %s", (long long)f->frame,
                         asm_channel_name(k), ac->record, pseq_strerror(rc));
                return rc;
            }
        }
        pseq_result_t rc = pseq_shading_init(&e->shading[k], &e->cal[k]);
        if (rc) {
            snprintf(message, 512, "frame %lld: %s camera: calibration record %zu is unusable (%s: exposure table, "
                                   "black and saturation levels, flat field)",
                     (long long)f->frame, asm_channel_name(k), ac->record, pseq_strerror(rc));
            return rc;
        }
        pseq_probe_source_t *s = &e->source[k];
        s->width = ac->width;
        s->height = ac->height;
        s->from_sphere = 1;
        s->view = ac->sphere;
        memcpy(s->alignment, ac->alignment, sizeof s->alignment);
        s->is_reference = k == in->reference;
    }
    return PSEQ_OK;
}

/* Whether a calibration's view is the mirror-ball mapping of the probe
 * itself; any other view belongs to the camera's image, not to this probe
 * (files written before sphere-view probes existed held resampled balls
 * beside their camera's perspective or off-centre view). */
static int is_inscribed_orthographic(const pseq_sphere_view_t *v, const pseq_probe_t *probe)
{
    return v->viewing == PSEQ_VIEW_ORTHOGRAPHIC && probe->width == probe->height &&
           v->center_px[0] == probe->width / 2.0 && v->center_px[1] == probe->height / 2.0 &&
           v->radius_px == probe->width / 2.0;
}

/* An imported probe: its own mapping, each channel's alignment from the
 * calibration of the probe's size, and for a camera's view of the sphere
 * (PSEQ_MAP_SPHERE_VIEW) that camera's sphere view, which says how the
 * stored pixels map to directions (spec/format.md §6.7). */
static pseq_result_t build_import(asm_epoch_cache_t *c, asm_epoch_t *e, const asm_frame_t *f,
                                  const pseq_probe_t *probe, char *message)
{
    const asm_inputs_t *in = c->inputs;
    const asm_calibration_t *own = NULL; /* the probe's camera's, in force at its frame */
    if (probe->mapping == PSEQ_MAP_SPHERE_VIEW) {
        for (size_t j = 0; j < in->cal_count; j++)
            if (in->cals[j].camera == probe->camera && in->cals[j].valid_from <= f->frame &&
                (!own || in->cals[j].valid_from >= own->valid_from))
                own = &in->cals[j];
        if (!own || !(own->sphere.radius_px > 0)) {
            snprintf(message, 512, "frame %lld: the probe is camera %u's view of the sphere, but that camera has no "
                     "calibration with a sphere for it", (long long)f->frame, probe->camera);
            return PSEQ_ERR_CORRUPT;
        }
        if (own->width != probe->width || own->height != probe->height) {
            snprintf(message, 512, "frame %lld: the probe is camera %u's view of the sphere at %ux%u, but its "
                     "calibration is for %ux%u images", (long long)f->frame, probe->camera, probe->width,
                     probe->height, own->width, own->height);
            return PSEQ_ERR_CORRUPT;
        }
    }
    for (int k = 0; k < 3; k++) {
        pseq_probe_source_t *s = &e->source[k];
        s->width = probe->width;
        s->height = probe->height;
        s->alignment[0] = 1;
        s->is_reference = k == 1;
        s->mapping = probe->mapping;
        const asm_calibration_t *ac = own ? own : f->cal[k] >= 0 ? &in->cals[f->cal[k]] : NULL;
        if (!ac)
            for (size_t j = 0; j < in->cal_count; j++) /* an import's single calibration */
                if (in->cals[j].valid_from <= f->frame)
                    ac = &in->cals[j];
        if (ac && ac->width == probe->width && ac->height == probe->height)
            memcpy(s->alignment, ac->alignment, sizeof s->alignment);
        if (own) {
            s->from_sphere = 1;
            s->view = own->sphere;
        } else if (probe->mapping == PSEQ_MAP_MIRROR_BALL && ac && ac->width == probe->width &&
                   ac->height == probe->height && is_inscribed_orthographic(&ac->sphere, probe)) {
            s->from_sphere = 1; /* the same mapping, with the calibration's rim exclusion */
            s->view = ac->sphere;
        }
    }
    return PSEQ_OK;
}

pseq_result_t asm_epoch_acquire(asm_epoch_cache_t *c, const asm_frame_t *f, const pseq_probe_t *probe,
                                asm_epoch_t **epoch, char message[512])
{
    int key[3] = { -1, -1, -1 };
    uint32_t probe_key[3] = { 0, 0, 0 };
    if (probe) {
        probe_key[0] = probe->mapping;
        probe_key[1] = probe->width;
        probe_key[2] = probe->height;
        for (int k = 0; k < 3; k++)
            key[k] = f->cal[k];
    } else {
        for (int k = 0; k < 3; k++)
            key[k] = f->cal[k];
    }
    pthread_mutex_lock(&c->lock);
    asm_epoch_t *e = NULL;
    for (;;) {
        for (int k = 0; k < ASM_EPOCH_CACHE; k++) {
            asm_epoch_t *h = &c->slots[k];
            if (h->valid && same_key(h, key, probe_key)) {
                h->users++;
                h->last_used = ++c->clock;
                pthread_mutex_unlock(&c->lock);
                *epoch = h;
                return PSEQ_OK;
            }
        }
        /* A free slot, or the least recently used one nobody holds. */
        for (int k = 0; k < ASM_EPOCH_CACHE; k++) {
            asm_epoch_t *h = &c->slots[k];
            if (!h->valid) {
                e = h;
                break;
            }
            if (h->users == 0 && (!e || h->last_used < e->last_used))
                e = h;
        }
        if (e)
            break;
        pthread_cond_wait(&c->changed, &c->lock);
    }
    if (e->valid)
        epoch_clear(c, e);
    memcpy(e->key, key, sizeof e->key);
    memcpy(e->probe_key, probe_key, sizeof e->probe_key);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    pseq_result_t rc = PSEQ_OK;
    if (probe)
        rc = build_import(c, e, f, probe, message);
    else
        rc = build_raw(c, e, f, message);
    /* Building takes a fraction of a second on all threads; the others wait
     * for it under the lock, which is what they would do anyway. */
    if (!rc && (rc = pseq_rig_cube_build(&e->cube, c->cube_size, e->source, c->threads)))
        snprintf(message, 512, "frame %lld: %s", (long long)f->frame,
                 rc == PSEQ_ERR_INVALID_ARGUMENT ? "a channel sees no direction at all (sphere outside the image?)"
                                                 : "out of memory for the resampling table");
    clock_gettime(CLOCK_MONOTONIC, &t1);
    c->build_seconds += (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    if (rc) {
        epoch_clear(c, e);
        pthread_mutex_unlock(&c->lock);
        return rc;
    }
    memcpy(e->key, key, sizeof e->key);
    memcpy(e->probe_key, probe_key, sizeof e->probe_key);
    e->valid = 1;
    e->users = 1;
    e->last_used = ++c->clock;
    pthread_mutex_unlock(&c->lock);
    *epoch = e;
    return PSEQ_OK;
}

void asm_epoch_release(asm_epoch_cache_t *c, asm_epoch_t *e)
{
    pthread_mutex_lock(&c->lock);
    e->users--;
    pthread_cond_broadcast(&c->changed);
    pthread_mutex_unlock(&c->lock);
}
