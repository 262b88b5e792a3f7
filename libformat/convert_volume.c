/* convert_volume.c — a probe volume through `pseq convert`: cropped to a
 * z or frame range, resampled along the axis (z_resample.h) and in angle
 * (probe_remap.h), stored in a new pixel type and codec, and streamed out a
 * slice at a time (pseq_write_volume_begin), so that memory holds a few
 * slices whatever the volume's length. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "convert_internal.h"
#include "probe_remap.h"
#include "pseq_pixel.h"
#include "volume_slices.h"
#include "z_resample.h"

#define MAX_SLICES (1u << 22)         /* most output slices a plan may make */
#define DROP_EVERY ((size_t)64 << 20) /* let consumed pages go after this many source bytes */

struct job {
    conv_t *c;
    size_t record;
    const pseq_volume_t *in;
    pseq_volume_t out;
    const z_plan_t *plan;
    int remap, same_pixels;
};

static int single_weight(const z_plan_t *plan, uint32_t k)
{
    return plan->first[k + 1] - plan->first[k] == 1 && plan->weights[plan->first[k]].weight == 1.0;
}

static pseq_result_t stream_slices(struct job *job)
{
    conv_t *c = job->c;
    const pseq_volume_t *v = job->in;
    const z_plan_t *plan = job->plan;
    size_t in_values = (size_t)v->width * v->height * v->channels;
    size_t out_pixels = (size_t)job->out.width * job->out.height;
    size_t out_values = out_pixels * job->out.channels, slice_in = pseq_volume_slice_bytes(v);
    size_t slice_out = pseq_volume_slice_bytes(&job->out);
    slice_cache_t cache;
    slice_cache_init(&cache, v);
    float *sum = malloc(in_values * sizeof(float));
    float *remapped = job->remap ? malloc(out_values * sizeof(float)) : NULL;
    void *encoded = malloc(slice_out);
    pseq_result_t rc = sum && encoded && (remapped || !job->remap) ? PSEQ_OK : PSEQ_ERR_OUT_OF_MEMORY;
    if (rc)
        conv_fail(c, rc, "%s: out of memory for volume slices of %ux%u", c->in_path, v->width, v->height);
    size_t since_drop = 0;
    pseq_probe_t src_geometry = { .mapping = v->mapping, .width = v->width, .height = v->height, .channels = v->channels };
    pseq_probe_t dst_geometry = { .mapping = job->out.mapping, .width = job->out.width, .height = job->out.height,
                                  .channels = job->out.channels };
    for (uint32_t k = 0; k < plan->count && !rc; k++) {
        const void *bytes;
        if (!job->remap && job->same_pixels && single_weight(plan, k)) {
            /* Nothing changes: the stored slice goes out as it is. */
            bytes = (const uint8_t *)v->pixels + (size_t)plan->weights[plan->first[k]].slice * slice_in;
        } else {
            rc = slice_compose(&cache, plan, k, sum);
            const float *values = sum;
            if (!rc && job->remap) {
                rc = probe_remap(&src_geometry, sum, &dst_geometry, 0, remapped);
                values = remapped;
            }
            if (!rc)
                rc = pseq_pixels_encode(job->out.pixel_type, job->out.channels, values, out_pixels, encoded);
            if (rc) {
                conv_fail(c, rc, "%s: volume slice %u: %s", c->in_path, k, pseq_strerror(rc));
                break;
            }
            bytes = encoded;
        }
        if ((rc = pseq_writer_put(c->w, bytes, slice_out))) {
            conv_fail(c, rc, "%s: %s", c->out_path, pseq_writer_message(c->w));
            break;
        }
        since_drop += slice_in * (plan->first[k + 1] - plan->first[k]);
        if (since_drop >= DROP_EVERY) {
            pseq_reader_drop_pages(c->r, job->record);
            since_drop = 0;
        }
    }
    slice_cache_free(&cache);
    free(sum);
    free(remapped);
    free(encoded);
    return rc;
}

pseq_result_t conv_volume(conv_t *c, size_t i)
{
    const pseq_convert_options_t *o = c->o;
    pseq_payload_t payload;
    pseq_volume_t v;
    pseq_result_t rc = pseq_reader_load(c->r, i, &payload);
    if (rc)
        return conv_fail(c, rc, "%s", pseq_reader_message(c->r));
    if ((rc = pseq_parse_volume(&payload, &v))) {
        pseq_payload_release(c->r, &payload);
        return conv_fail(c, rc, "%s: volume record %zu: %s", c->in_path, i, pseq_strerror(rc));
    }
    c->rep.slices_in += v.count;
    uint32_t *kept = malloc(v.count * sizeof *kept), n = 0;
    if (!kept) {
        pseq_payload_release(c->r, &payload);
        return conv_fail(c, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory", c->in_path);
    }
    for (uint32_t k = 0; k < v.count; k++) {
        const pseq_volume_entry_t *e = &v.entries[k];
        if (e->z >= o->z_first_m && e->z <= o->z_last_m && e->frame >= o->frame_first && e->frame <= o->frame_last)
            kept[n++] = k;
    }
    z_plan_t plan = { 0 };
    if (n == 0) {
        c->rep.dropped++;
    } else {
        rc = o->spacing_m > 0 ? z_plan_make(v.entries, kept[0], kept[n - 1], o->spacing_m, MAX_SLICES, &plan)
                              : z_plan_subset(v.entries, kept, n, &plan);
        if (rc == PSEQ_ERR_LIMIT)
            conv_fail(c, rc, "%s: a spacing of %g m makes more than %u slices", c->in_path, o->spacing_m, MAX_SLICES);
        else if (rc)
            conv_fail(c, rc, "%s: out of memory planning the volume", c->in_path);
    }
    int untouched = n == v.count && !(o->spacing_m > 0) && !conv_changes_geometry(o, v.mapping, v.width, v.height) &&
                    (!o->volume_pixel || o->volume_pixel == v.pixel_type);
    if (n && !rc && untouched) {
        /* Only the codec may change: the record goes over whole. */
        c->rep.slices_out += v.count;
        c->rep.pixel_bytes += (uint64_t)pseq_volume_slice_bytes(&v) * n;
        rc = conv_copy_record(c, i);
    } else if (n && !rc) {
        struct job job = { .c = c, .record = i, .in = &v, .out = v, .plan = &plan };
        conv_geometry(o, v.mapping, v.width, v.height, &job.out.mapping, &job.out.width, &job.out.height);
        if (o->volume_pixel)
            job.out.pixel_type = o->volume_pixel;
        job.out.count = plan.count;
        job.out.entries = plan.entries;
        job.out.pixels = NULL;
        job.remap = job.out.mapping != v.mapping || job.out.width != v.width || job.out.height != v.height;
        job.same_pixels = job.out.pixel_type == v.pixel_type;
        if ((rc = pseq_write_volume_begin(c->w, &job.out, conv_codec_for(c, i))))
            conv_fail(c, rc, "%s: %s", c->out_path, pseq_writer_message(c->w));
        if (!rc)
            rc = stream_slices(&job);
        if (!rc && (rc = pseq_write_volume_end(c->w, &job.out)))
            conv_fail(c, rc, "%s: %s", c->out_path, pseq_writer_message(c->w));
        if (!rc) {
            c->rep.slices_out += plan.count;
            c->rep.rewritten++;
            c->rep.pixel_bytes += (uint64_t)pseq_volume_slice_bytes(&v) * n;
        }
    }
    z_plan_free(&plan);
    free(kept);
    pseq_payload_release(c->r, &payload);
    return rc;
}
