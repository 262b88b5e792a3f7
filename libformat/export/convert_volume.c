/* convert_volume.c — a probe volume through `pseq convert`: cropped to a
 * z or frame range, reduced to the slices it needs (volume_adaptive.h),
 * resampled along the axis (z_resample.h) and in angle (probe_remap.h),
 * stored in a new pixel type, record codec or transform codec, and
 * streamed a slice (or, coded, a block) at a time, so that memory holds a
 * few slices whatever the volume's length. Sources are volume records or
 * volume-coded ones (decoded a block at a time, volume_slices.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "convert_internal.h"
#include "probe_remap.h"
#include "pseq_codec.h"
#include "pseq_pixel.h"
#include "volume_adaptive.h"
#include "volume_slices.h"
#include "z_resample.h"

#define MAX_SLICES (1u << 22)         /* most output slices a plan may make */
#define DROP_EVERY ((size_t)4 << 20) /* let consumed pages go after this many source bytes */
#define DEFAULT_BLOCK 16

struct job {
    conv_t *c;
    size_t record;
    const pseq_volume_t *in;     /* source geometry (and pixels, when plain) */
    const pseq_volume_coded_t *coded_in;
    pseq_volume_t out;
    const z_plan_t *plan;
    int remap, same_pixels;
    slice_cache_t cache;
    float *sum, *remapped;       /* one slice in the source and in the output geometry */
    size_t since_drop;
};

static int single_weight(const z_plan_t *plan, uint32_t k)
{
    return plan->first[k + 1] - plan->first[k] == 1 && plan->weights[plan->first[k]].weight == 1.0;
}

/* Output slice k as floats in the output geometry (borrowed from the job). */
static pseq_result_t produce(struct job *job, uint32_t k, const float **values)
{
    pseq_result_t rc = slice_compose(&job->cache, job->plan, k, job->sum);
    if (!rc && job->remap) {
        pseq_probe_t src = { .mapping = job->in->mapping, .width = job->in->width, .height = job->in->height,
                             .channels = job->in->channels };
        pseq_probe_t dst = { .mapping = job->out.mapping, .width = job->out.width, .height = job->out.height,
                             .channels = job->out.channels };
        rc = probe_remap(&src, job->sum, NULL, &dst, 0, job->remapped);
    }
    *values = job->remap ? job->remapped : job->sum;
    /* Mapped source pages are let go now and then; pointers stay valid. */
    job->since_drop += pseq_volume_slice_bytes(job->in) * (job->plan->first[k + 1] - job->plan->first[k]);
    if (job->since_drop >= DROP_EVERY) {
        pseq_reader_drop_pages(job->c->r, job->record);
        job->since_drop = 0;
    }
    return rc;
}

/* Plain output: slices streamed into a volume record. */
static pseq_result_t write_plain(struct job *job, int codec)
{
    conv_t *c = job->c;
    const z_plan_t *plan = job->plan;
    size_t out_pixels = (size_t)job->out.width * job->out.height, slice_out = pseq_volume_slice_bytes(&job->out);
    void *encoded = malloc(slice_out);
    if (!encoded)
        return conv_fail(c, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory for a volume slice", c->in_path);
    uint64_t start = pseq_writer_bytes(c->w);
    pseq_result_t rc = pseq_write_volume_begin(c->w, &job->out, codec);
    if (rc)
        conv_fail(c, rc, "%s: %s", c->out_path, pseq_writer_message(c->w));
    for (uint32_t k = 0; k < plan->count && !rc; k++) {
        const void *bytes = encoded;
        if (!job->coded_in && !job->remap && job->same_pixels && single_weight(plan, k)) {
            /* Nothing changes: the stored slice goes out as it is. */
            bytes = (const uint8_t *)job->in->pixels +
                    (size_t)plan->weights[plan->first[k]].slice * pseq_volume_slice_bytes(job->in);
        } else {
            const float *values;
            if (!(rc = produce(job, k, &values)))
                rc = pseq_pixels_encode(job->out.pixel_type, job->out.channels, values, out_pixels, encoded);
            if (rc) {
                conv_fail(c, rc, "%s: volume slice %u: %s", c->in_path, k, pseq_strerror(rc));
                break;
            }
        }
        if ((rc = pseq_writer_put(c->w, bytes, slice_out)))
            conv_fail(c, rc, "%s: %s", c->out_path, pseq_writer_message(c->w));
    }
    if (!rc && (rc = pseq_write_volume_end(c->w, &job->out)))
        conv_fail(c, rc, "%s: %s", c->out_path, pseq_writer_message(c->w));
    c->rep.volume_bytes = pseq_writer_bytes(c->w) - start;
    free(encoded);
    return rc;
}

/* Coded output: blocks of slices through the wavelet codec (pseq_codec.h),
 * then one volume-coded record. The coded bytes are held until the record
 * is written: a fraction of the volume. */
static pseq_result_t write_coded(struct job *job)
{
    conv_t *c = job->c;
    const pseq_convert_options_t *o = c->o;
    const z_plan_t *plan = job->plan;
    uint32_t per = o->codec_block ? o->codec_block : DEFAULT_BLOCK;
    size_t values = (size_t)job->out.width * job->out.height * job->out.channels;
    uint32_t blocks = (plan->count + per - 1) / per;
    pseq_wavelet_options_t wo = PSEQ_WAVELET_OPTIONS;
    wo.step = o->codec_step;
    wo.error = o->codec_error > 0 ? o->codec_error
                                  : (job->coded_in && isfinite(job->coded_in->error) && job->coded_in->error > 0
                                         ? job->coded_in->error
                                         : 0.01);
    float *block = malloc((size_t)per * values * sizeof(float));
    pseq_volume_block_t *table = calloc(blocks, sizeof *table);
    uint8_t *data = NULL;
    size_t data_size = 0;
    double worst = 0, energy = 0, error_energy = 0;
    pseq_result_t rc = block && table ? PSEQ_OK : PSEQ_ERR_OUT_OF_MEMORY;
    if (rc)
        conv_fail(c, rc, "%s: out of memory for a block of %u slices", c->in_path, per);
    for (uint32_t b = 0; b < blocks && !rc; b++) {
        uint32_t first = b * per, n = plan->count - first < per ? plan->count - first : per;
        for (uint32_t k = 0; k < n && !rc; k++) {
            const float *v;
            if (!(rc = produce(job, first + k, &v)))
                memcpy(block + (size_t)k * values, v, values * sizeof(float));
        }
        uint8_t *bytes = NULL;
        size_t size = 0;
        double err = 0, step = 0;
        if (!rc)
            rc = pseq_wavelet_encode(block, job->out.width, job->out.height, job->out.channels, n, &wo, &bytes,
                                     &size, &err, &step);
        if (rc) {
            conv_fail(c, rc, "%s: coding volume slices %u..%u: %s", c->in_path, first, first + n - 1,
                      pseq_strerror(rc));
            break;
        }
        uint8_t *grown = realloc(data, data_size + size);
        if (!grown) {
            free(bytes);
            rc = conv_fail(c, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory for the coded volume", c->in_path);
            break;
        }
        data = grown;
        memcpy(data + data_size, bytes, size);
        table[b] = (pseq_volume_block_t){ first, n, data_size, size, 0 };
        data_size += size;
        free(bytes);
        /* The whole volume's error from the blocks': energies add. */
        double e = 0;
        for (size_t i = 0; i < (size_t)n * values; i++)
            if (isfinite(block[i])) /* non-finite values code as 0 (pseq_codec.h) */
                e += (double)block[i] * block[i];
        energy += e;
        error_energy += err * err * e;
        worst = err > worst ? err : worst;
        if (o->progress)
            o->progress(o->progress_user, c->progress_done, c->progress_total);
    }
    if (!rc) {
        pseq_volume_coded_t cv = { .volume = job->out, .codec = PSEQ_VOLUME_CODEC_WAVELET, .block_count = blocks,
                                   .blocks = table, .data = data, .data_size = data_size,
                                   .error = energy > 0 ? sqrt(error_energy / energy) : 0 };
        uint64_t start = pseq_writer_bytes(c->w);
        if ((rc = pseq_write_volume_coded(c->w, &cv)))
            conv_fail(c, rc, "%s: %s", c->out_path, pseq_writer_message(c->w));
        c->rep.volume_bytes = pseq_writer_bytes(c->w) - start;
        c->rep.volume_error = cv.error;
    }
    free(block);
    free(table);
    free(data);
    return rc;
}

/* Which output: plain unless coding is asked for, or kept. */
static int output_coded(const conv_t *c, int input_coded)
{
    int vc = c->o->volume_codec;
    return vc == PSEQ_VOLUME_CODEC_WAVELET || (vc == PSEQ_CONVERT_KEEP_CODEC && input_coded);
}

pseq_result_t conv_volume(conv_t *c, size_t i)
{
    const pseq_convert_options_t *o = c->o;
    pseq_record_info_t info;
    pseq_reader_info(c->r, i, &info);
    int input_coded = info.kind == PSEQ_KIND_VOLUME_CODED;
    pseq_payload_t payload;
    pseq_volume_coded_t coded;
    pseq_volume_t *v = &coded.volume;
    pseq_result_t rc = pseq_reader_load(c->r, i, &payload);
    if (rc)
        return conv_fail(c, rc, "%s: %s", c->in_path, pseq_reader_message(c->r));
    rc = input_coded ? pseq_parse_volume_coded(&payload, &coded) : pseq_parse_volume(&payload, v);
    if (rc) {
        pseq_payload_release(c->r, &payload);
        return conv_fail(c, rc, "%s: %s record %zu: %s", c->in_path, pseq_kind_name(info.kind), i, pseq_strerror(rc));
    }
    c->rep.slices_in += v->count;
    uint32_t *kept = malloc(v->count * sizeof *kept), n = 0;
    uint32_t *chosen = malloc(v->count * sizeof *chosen);
    if (!kept || !chosen) {
        free(kept);
        free(chosen);
        pseq_payload_release(c->r, &payload);
        return conv_fail(c, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory", c->in_path);
    }
    for (uint32_t k = 0; k < v->count; k++) {
        const pseq_volume_entry_t *e = &v->entries[k];
        if (e->z >= o->z_first_m && e->z <= o->z_last_m && e->frame >= o->frame_first && e->frame <= o->frame_last)
            kept[n++] = k;
    }
    struct job job = { .c = c, .record = i, .in = v, .coded_in = input_coded ? &coded : NULL, .out = *v };
    if (input_coded)
        slice_cache_init_coded(&job.cache, &coded);
    else
        slice_cache_init(&job.cache, v);
    if (n && o->adaptive_error > 0) {
        uint32_t m;
        double worst;
        if ((rc = adaptive_select(&job.cache, kept, n, o->adaptive_error, chosen, &m, &worst)))
            conv_fail(c, rc, "%s: choosing the slices the volume needs: %s", c->in_path, pseq_strerror(rc));
        memcpy(kept, chosen, m * sizeof *kept);
        n = m;
        c->rep.volume_error = worst;
    }
    int untouched = n == v->count && !(o->spacing_m > 0) && !conv_changes_geometry(o, v->mapping, v->width, v->height) &&
                    (!o->volume_pixel || o->volume_pixel == v->pixel_type) && output_coded(c, input_coded) == input_coded &&
                    !(input_coded && (o->codec_error > 0 || o->codec_step > 0));
    z_plan_t plan = { 0 };
    if (rc) {
        /* reported above */
    } else if (n == 0) {
        c->rep.dropped++;
    } else if (untouched) {
        /* At most the record codec changes: the record goes over whole. */
        c->rep.slices_out += v->count;
        c->rep.pixel_bytes += input_coded ? coded.data_size : (uint64_t)pseq_volume_slice_bytes(v) * n;
        rc = conv_copy_record(c, i);
        c->rep.volume_bytes = info.stored_size + 64;
    } else {
        rc = o->spacing_m > 0 ? z_plan_make(v->entries, kept[0], kept[n - 1], o->spacing_m, MAX_SLICES, &plan)
                              : z_plan_subset(v->entries, kept, n, &plan);
        if (rc == PSEQ_ERR_LIMIT)
            conv_fail(c, rc, "%s: a spacing of %g m makes more than %u slices", c->in_path, o->spacing_m, MAX_SLICES);
        else if (rc)
            conv_fail(c, rc, "%s: out of memory planning the volume", c->in_path);
    }
    if (n && !rc && !untouched) {
        job.plan = &plan;
        conv_geometry(o, v->mapping, v->width, v->height, &job.out.mapping, &job.out.width, &job.out.height);
        if (o->volume_pixel)
            job.out.pixel_type = o->volume_pixel;
        job.out.count = plan.count;
        job.out.entries = plan.entries;
        job.out.pixels = NULL;
        job.remap = job.out.mapping != v->mapping || job.out.width != v->width || job.out.height != v->height;
        job.same_pixels = job.out.pixel_type == v->pixel_type;
        /* Pre-flight: a slice summed, resampled and encoded (or a block of
         * them coded); the slices written. */
        double in_values = (double)v->width * v->height * v->channels;
        double out_values = (double)job.out.width * job.out.height * v->channels;
        double coded_block = output_coded(c, input_coded) ? (o->codec_block ? o->codec_block : DEFAULT_BLOCK) : 0;
        rc = conv_preflight(c, (in_values + out_values * (2 + coded_block)) * sizeof(float),
                            (double)pseq_pixel_bytes(job.out.pixel_type, 1, 1) * out_values * plan.count);
    }
    if (n && !rc && !untouched) {
        job.sum = malloc((size_t)v->width * v->height * v->channels * sizeof(float));
        job.remapped = job.remap ? malloc((size_t)job.out.width * job.out.height * v->channels * sizeof(float)) : NULL;
        if (!job.sum || (job.remap && !job.remapped))
            rc = conv_fail(c, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory for volume slices", c->in_path);
        if (!rc)
            rc = output_coded(c, input_coded) ? write_coded(&job) : write_plain(&job, conv_codec_for(c, i));
        if (!rc) {
            c->rep.slices_out += plan.count;
            c->rep.rewritten++;
            c->rep.pixel_bytes += input_coded ? coded.data_size : (uint64_t)pseq_volume_slice_bytes(v) * n;
        }
        free(job.sum);
        free(job.remapped);
    }
    slice_cache_free(&job.cache);
    z_plan_free(&plan);
    free(kept);
    free(chosen);
    pseq_payload_release(c->r, &payload);
    return rc;
}
