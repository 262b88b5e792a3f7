/* verify_sphere_view.c — pseq verify's check that every sphere-view probe
 * has the calibration it maps through (spec/format.md §6.7, §5, §11). */
#include "verify_sphere_view.h"

#include <stdio.h>
#include <stdlib.h>

static pseq_result_t push(const pseq_context_t *ctx, sphere_view_entry_t **list, size_t *count, size_t *cap,
                          const sphere_view_entry_t *e)
{
    if (*count == *cap) {
        size_t n = *cap ? *cap * 2 : 16;
        sphere_view_entry_t *grown = ctx_alloc(ctx, n * sizeof *grown);
        if (!grown)
            return PSEQ_ERR_OUT_OF_MEMORY;
        if (*count)
            memcpy(grown, *list, *count * sizeof *grown);
        ctx_free(ctx, *list);
        *list = grown;
        *cap = n;
    }
    (*list)[(*count)++] = *e;
    return PSEQ_OK;
}

pseq_result_t sphere_view_rule_note(sphere_view_rule_t *rule, const pseq_context_t *ctx, uint64_t offset,
                                    uint16_t kind, const pseq_payload_t *p)
{
    if (kind == PSEQ_KIND_CALIBRATION) {
        pseq_calibration_t c;
        if (pseq_parse_calibration(p, &c))
            return PSEQ_OK; /* reported by the typed check */
        sphere_view_entry_t e = { offset, c.camera, c.valid_from_frame, c.width, c.height, c.sphere.radius_px > 0 };
        return push(ctx, &rule->calibrations, &rule->calibration_count, &rule->calibration_cap, &e);
    }
    if (kind == PSEQ_KIND_PROBE) {
        pseq_probe_t pr;
        if (pseq_parse_probe(p, &pr) || pr.mapping != PSEQ_MAP_SPHERE_VIEW)
            return PSEQ_OK;
        sphere_view_entry_t e = { offset, pr.camera, pr.frame, pr.width, pr.height, 0 };
        return push(ctx, &rule->probes, &rule->probe_count, &rule->probe_cap, &e);
    }
    return PSEQ_OK;
}

/* Camera, then first frame, then file order: the last of a run of equal
 * (camera, frame) is the one in force (§5, as pseq_find_calibration). */
static int by_camera_frame(const void *a, const void *b)
{
    const sphere_view_entry_t *x = a, *y = b;
    if (x->camera != y->camera)
        return x->camera < y->camera ? -1 : 1;
    if (x->frame != y->frame)
        return x->frame < y->frame ? -1 : 1;
    return (x->offset > y->offset) - (x->offset < y->offset);
}

/* The calibration of `camera` in force at `frame`: the last sorted entry
 * at or before (camera, frame), or NULL. */
static const sphere_view_entry_t *in_force(const sphere_view_rule_t *rule, uint32_t camera, int64_t frame)
{
    size_t lo = 0, hi = rule->calibration_count; /* first entry after (camera, frame) */
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        const sphere_view_entry_t *e = &rule->calibrations[mid];
        if (e->camera < camera || (e->camera == camera && e->frame <= frame))
            lo = mid + 1;
        else
            hi = mid;
    }
    if (lo == 0 || rule->calibrations[lo - 1].camera != camera)
        return NULL;
    return &rule->calibrations[lo - 1];
}

void sphere_view_rule_check(sphere_view_rule_t *rule, void (*fn)(void *user, uint64_t offset, const char *message),
                            void *user)
{
    if (rule->calibration_count > 1)
        qsort(rule->calibrations, rule->calibration_count, sizeof *rule->calibrations, by_camera_frame);
    char msg[PSEQ_MESSAGE_SIZE];
    for (size_t i = 0; i < rule->probe_count; i++) {
        const sphere_view_entry_t *p = &rule->probes[i];
        const sphere_view_entry_t *c = in_force(rule, p->camera, p->frame);
        if (!c)
            snprintf(msg, sizeof msg,
                     "sphere-view probe of frame %lld: no calibration of camera %u holds at that frame, so "
                     "nothing says how it maps (§6.7)", (long long)p->frame, p->camera);
        else if (c->width != p->width || c->height != p->height)
            snprintf(msg, sizeof msg,
                     "sphere-view probe of frame %lld is %ux%u, but the calibration of camera %u in force (offset "
                     "%llu) is %ux%u (§6.7)", (long long)p->frame, p->width, p->height, p->camera,
                     (unsigned long long)c->offset, c->width, c->height);
        else if (!c->has_sphere)
            snprintf(msg, sizeof msg,
                     "sphere-view probe of frame %lld: the calibration of camera %u in force (offset %llu) holds "
                     "no sphere (radius 0 px) (§6.7)", (long long)p->frame, p->camera,
                     (unsigned long long)c->offset);
        else
            continue;
        fn(user, p->offset, msg);
    }
}

void sphere_view_rule_free(sphere_view_rule_t *rule, const pseq_context_t *ctx)
{
    ctx_free(ctx, rule->calibrations);
    ctx_free(ctx, rule->probes);
    memset(rule, 0, sizeof *rule);
}
