/* probe_select.c — choosing probes from probe records or volume slices
 * (pseq_probes.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_pixel.h"
#include "pseq_probes.h"

static int chosen(const pseq_probe_selection_t *sel, const pseq_probe_t *p)
{
    if (p->frame < sel->frame_first || p->frame > sel->frame_last)
        return 0;
    if (sel->frame_set_count) {
        size_t k = 0;
        while (k < sel->frame_set_count && !(p->frame >= sel->frame_sets[k][0] && p->frame <= sel->frame_sets[k][1]))
            k++;
        if (k == sel->frame_set_count)
            return 0;
    }
    if (sel->camera != PSEQ_ANY_CAMERA && p->camera != sel->camera)
        return 0;
    int truth = (p->flags & PSEQ_PROBE_GROUND_TRUTH) != 0;
    if ((sel->truth == PSEQ_SELECT_MEASURED && truth) || (sel->truth == PSEQ_SELECT_GROUND_TRUTH && !truth))
        return 0;
    if (sel->assembled == PSEQ_SELECT_UNASSEMBLED && (p->flags & PSEQ_PROBE_ASSEMBLED))
        return 0;
    if (isinf(sel->z_first_m) && isinf(sel->z_last_m) && sel->z_first_m < 0 && sel->z_last_m > 0)
        return 1;
    return isfinite(p->axis_z) && p->axis_z >= sel->z_first_m && p->axis_z <= sel->z_last_m;
}

static pseq_result_t push(pseq_probe_list_t *list, size_t *cap, const pseq_probe_item_t *item)
{
    if (list->count == *cap) {
        size_t n = *cap ? *cap * 2 : 64;
        pseq_probe_item_t *grown = realloc(list->items, n * sizeof *grown);
        if (!grown)
            return PSEQ_ERR_OUT_OF_MEMORY;
        list->items = grown;
        *cap = n;
    }
    list->items[list->count++] = *item;
    return PSEQ_OK;
}

/* The probe header of slice k of a volume: the slice is a world-frame probe. */
static void slice_header(const pseq_volume_t *v, uint32_t k, pseq_probe_t *p)
{
    const pseq_volume_entry_t *e = &v->entries[k];
    memset(p, 0, sizeof *p);
    p->frame = e->frame;
    p->camera = PSEQ_NO_CAMERA;
    p->mapping = v->mapping;
    p->width = v->width;
    p->height = v->height;
    p->channels = v->channels;
    p->pixel_type = v->pixel_type;
    memcpy(p->position, e->position, sizeof p->position);
    /* Volume pixels are in world directions (pseq_records.h). */
    p->orientation[0] = 1;
    p->axis_z = e->z;
}

static pseq_result_t select_volume(pseq_reader_t *r, const pseq_probe_selection_t *sel, pseq_probe_list_t *list,
                                   char *msg)
{
    size_t i, cap = 0;
    const char *path = pseq_reader_path(r);
    if (pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i) != PSEQ_OK) {
        if (pseq_reader_find(r, PSEQ_KIND_VOLUME_CODED, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i) == PSEQ_OK)
            snprintf(msg, 512, "%s: holds a coded volume only; decode it first (pseq convert --volume-codec none)",
                     path);
        else
            snprintf(msg, 512, "%s: holds no probe volume", path);
        return PSEQ_ERR_NOT_FOUND;
    }
    pseq_payload_t p;
    pseq_volume_t v;
    pseq_result_t rc = pseq_reader_load(r, i, &p);
    if (rc) {
        snprintf(msg, 512, "%s: %s", pseq_reader_path(r), pseq_reader_message(r));
        return rc;
    }
    if ((rc = pseq_parse_volume(&p, &v))) {
        pseq_payload_release(r, &p);
        snprintf(msg, 512, "%s: volume record %zu: %s", path, i, pseq_strerror(rc));
        return rc;
    }
    for (uint32_t k = 0; k < v.count && !rc; k++) {
        pseq_probe_item_t item = { .record = i, .slice = k };
        slice_header(&v, k, &item.header);
        if (chosen(sel, &item.header))
            rc = push(list, &cap, &item);
    }
    pseq_payload_release(r, &p);
    return rc;
}

/* Order of frame, camera and truth flag (0: the same probe of a frame). */
static int frame_camera_order(const pseq_probe_item_t *x, const pseq_probe_item_t *y)
{
    int tx = (x->header.flags & PSEQ_PROBE_GROUND_TRUTH) != 0, ty = (y->header.flags & PSEQ_PROBE_GROUND_TRUTH) != 0;
    if (x->header.frame != y->header.frame)
        return x->header.frame < y->header.frame ? -1 : 1;
    if (x->header.camera != y->header.camera)
        return x->header.camera < y->header.camera ? -1 : 1;
    return tx - ty;
}

/* Items by frame, camera and truth, then file order. */
static int by_frame_camera(const void *a, const void *b)
{
    const pseq_probe_item_t *x = *(pseq_probe_item_t *const *)a, *y = *(pseq_probe_item_t *const *)b;
    int o = frame_camera_order(x, y);
    return o ? o : (x < y ? -1 : x > y);
}

/* PSEQ_SELECT_PREFER_ASSEMBLED: where a frame and camera (and truth flag)
 * have an assembled probe, leave out the others — the probe the assembled
 * one was derived from — keeping file order. */
static pseq_result_t prefer_assembled(pseq_probe_list_t *list)
{
    pseq_probe_item_t **order = malloc((list->count ? list->count : 1) * sizeof *order);
    unsigned char *drop = calloc(list->count ? list->count : 1, 1);
    if (!order || !drop) {
        free(order);
        free(drop);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < list->count; i++)
        order[i] = &list->items[i];
    qsort(order, list->count, sizeof *order, by_frame_camera);
    for (size_t a = 0, b; a < list->count; a = b) {
        int any = 0;
        for (b = a; b < list->count && frame_camera_order(order[a], order[b]) == 0; b++)
            any |= (order[b]->header.flags & PSEQ_PROBE_ASSEMBLED) != 0;
        for (size_t k = a; any && k < b; k++)
            if (!(order[k]->header.flags & PSEQ_PROBE_ASSEMBLED))
                drop[order[k] - list->items] = 1;
    }
    size_t kept = 0;
    for (size_t i = 0; i < list->count; i++)
        if (!drop[i])
            list->items[kept++] = list->items[i];
    list->superseded = list->count - kept;
    list->count = kept;
    free(order);
    free(drop);
    return PSEQ_OK;
}

pseq_result_t pseq_probes_select(pseq_reader_t *r, const pseq_probe_selection_t *sel, pseq_probe_list_t *list,
                                 char message[512])
{
    memset(list, 0, sizeof *list);
    message[0] = 0;
    const char *path = pseq_reader_path(r);
    pseq_result_t rc = PSEQ_OK;
    size_t seen = 0, cap = 0;
    if (sel->from_volume) {
        rc = select_volume(r, sel, list, message);
    } else {
        size_t i = 0;
        while (!rc && pseq_reader_find(r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK) {
            pseq_payload_t p;
            pseq_probe_item_t item = { .record = i };
            seen++;
            if ((rc = pseq_reader_load(r, i, &p))) {
                snprintf(message, 512, "%s: %s", pseq_reader_path(r), pseq_reader_message(r));
                break;
            }
            if ((rc = pseq_parse_probe(&p, &item.header))) {
                snprintf(message, 512, "%s: probe record %zu: %s", path, i, pseq_strerror(rc));
            } else {
                item.header.pixels = NULL;
                if (chosen(sel, &item.header))
                    rc = push(list, &cap, &item);
            }
            pseq_payload_release(r, &p);
            pseq_reader_drop_pages(r, i);
            i++;
        }
        if (!rc && seen == 0) {
            snprintf(message, 512, "%s: holds no probes", path);
            rc = PSEQ_ERR_NOT_FOUND;
        }
        if (!rc && sel->assembled == PSEQ_SELECT_PREFER_ASSEMBLED)
            rc = prefer_assembled(list);
    }
    if (rc == PSEQ_ERR_OUT_OF_MEMORY)
        snprintf(message, 512, "%s: out of memory listing probes", path);
    if (!rc && list->count == 0) {
        snprintf(message, 512, "%s: no probe matches the chosen frames, positions and camera", path);
        rc = PSEQ_ERR_NOT_FOUND;
    }
    if (rc)
        pseq_probe_list_free(list);
    return rc;
}

void pseq_probe_list_free(pseq_probe_list_t *list)
{
    if (!list)
        return;
    free(list->items);
    list->items = NULL;
    list->count = 0;
}

void pseq_probe_loader_release(pseq_probe_loader_t *l)
{
    if (!l || !l->loaded)
        return;
    pseq_payload_release(l->reader, &l->payload);
    pseq_reader_drop_pages(l->reader, l->record);
    l->loaded = 0;
}

pseq_result_t pseq_probe_loader_get(pseq_probe_loader_t *l, const pseq_probe_item_t *item, pseq_probe_t *probe)
{
    if (!l || !item || !probe)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (!l->loaded || l->record != item->record) {
        pseq_probe_loader_release(l);
        pseq_result_t rc = pseq_reader_load(l->reader, item->record, &l->payload);
        if (rc)
            return rc;
        l->record = item->record;
        l->loaded = 1;
    }
    pseq_record_info_t info;
    pseq_reader_info(l->reader, item->record, &info);
    if (info.kind == PSEQ_KIND_PROBE)
        return pseq_parse_probe(&l->payload, probe);
    pseq_volume_t v;
    pseq_result_t rc = pseq_parse_volume(&l->payload, &v);
    if (rc)
        return rc;
    if (item->slice >= v.count)
        return PSEQ_ERR_INVALID_ARGUMENT;
    slice_header(&v, item->slice, probe);
    probe->pixels = (const uint8_t *)v.pixels + (size_t)item->slice * pseq_volume_slice_bytes(&v);
    return PSEQ_OK;
}

pseq_result_t pseq_probe_pixels_float(const pseq_probe_t *p, float *out)
{
    return pseq_pixels_decode(p->pixel_type, p->channels, p->pixels, (size_t)p->width * p->height, out);
}
