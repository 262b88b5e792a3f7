/* convert.c — `pseq convert`: the record loop, the copying of records and
 * the provenance record (pseq_convert.h). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "convert_internal.h"
#include "pseq_mapping.h"
#include "pseq_pixel.h"
#include "libformat/util/utc_time.h"


pseq_result_t conv_fail(conv_t *c, pseq_result_t code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->message, PSEQ_MESSAGE_SIZE, fmt, ap);
    va_end(ap);
    return code;
}

pseq_result_t scratch_reserve(scratch_t *s, size_t bytes)
{
    if (bytes <= s->size)
        return PSEQ_OK;
    void *p = realloc(s->data, bytes);
    if (!p)
        return PSEQ_ERR_OUT_OF_MEMORY;
    s->data = p;
    s->size = bytes;
    return PSEQ_OK;
}

void scratch_free(scratch_t *s)
{
    free(s->data);
    s->data = NULL;
    s->size = 0;
}

int conv_codec_for(const conv_t *c, size_t record)
{
    if (c->o->codec != PSEQ_CONVERT_KEEP_CODEC)
        return c->o->codec;
    pseq_record_info_t info;
    pseq_reader_info(c->r, record, &info);
    return info.codec;
}

void conv_geometry(const pseq_convert_options_t *o, uint32_t mapping, uint32_t width, uint32_t height, uint32_t *m,
                   uint32_t *w, uint32_t *h)
{
    *m = o->mapping ? o->mapping : mapping;
    if (o->width && o->height) {
        *w = o->width;
        *h = o->height;
    } else if (*m == mapping) {
        *w = width;
        *h = height;
    } else {
        /* Another mapping at the same angular resolution: latlong 2H×H, the
         * square and disc mappings H×H. */
        *w = *m == PSEQ_MAP_LATLONG ? 2 * height : height;
        *h = height;
    }
}

int conv_changes_geometry(const pseq_convert_options_t *o, uint32_t mapping, uint32_t width, uint32_t height)
{
    uint32_t m, w, h;
    conv_geometry(o, mapping, width, height, &m, &w, &h);
    return m != mapping || w != width || h != height;
}

pseq_result_t conv_copy_record(conv_t *c, size_t i)
{
    pseq_record_info_t info;
    pseq_reader_info(c->r, i, &info);
    const pseq_convert_options_t *o = c->o;
    pseq_result_t rc;
    /* Stored bytes go over as they are unless a codec, or a level, is asked for. */
    int verbatim = o->codec == PSEQ_CONVERT_KEEP_CODEC || (o->codec == info.codec && !(o->zstd_level && o->codec));
    if (verbatim) {
        if ((rc = pseq_writer_copy(c->w, c->r, i))) /* the input's damage, or the output's write */
            return *pseq_writer_message(c->w) ? conv_fail(c, rc, "%s: %s", c->out_path, pseq_writer_message(c->w))
                                              : conv_fail(c, rc, "%s: %s", c->in_path, pseq_reader_message(c->r));
        c->rep.copied++;
        return PSEQ_OK;
    }
    pseq_payload_t p;
    if ((rc = pseq_reader_load(c->r, i, &p)))
        return conv_fail(c, rc, "%s: %s", c->in_path, pseq_reader_message(c->r));
    pseq_record_header_t h = { info.kind, info.flags, info.camera, info.frame, info.time_us, o->codec, o->zstd_level };
    pseq_span_t span = { p.data, p.size };
    rc = pseq_writer_append(c->w, &h, &span, 1);
    pseq_payload_release(c->r, &p);
    if (rc)
        return conv_fail(c, rc, "%s", pseq_writer_message(c->w));
    c->rep.rewritten++;
    return PSEQ_OK;
}

/* Frame-keyed records outside the frame range are dropped. */
static int frame_kept(const pseq_convert_options_t *o, int64_t frame)
{
    return frame == PSEQ_NO_FRAME || (frame >= o->frame_first && frame <= o->frame_last);
}

static pseq_result_t conv_gap(conv_t *c, size_t i)
{
    pseq_payload_t p;
    pseq_gap_t g;
    pseq_result_t rc = pseq_reader_load(c->r, i, &p);
    if (rc)
        return conv_fail(c, rc, "%s: %s", c->in_path, pseq_reader_message(c->r));
    rc = pseq_parse_gap(&p, &g);
    pseq_payload_release(c->r, &p);
    if (rc)
        return conv_fail(c, rc, "%s: gap record %zu: %s", c->in_path, i, pseq_strerror(rc));
    /* A gap stays when any frame it affects is kept. */
    int64_t last = g.first_frame + (g.count > 0 ? g.count - 1 : 0);
    if (last < c->o->frame_first || g.first_frame > c->o->frame_last) {
        c->rep.dropped++;
        return PSEQ_OK;
    }
    return conv_copy_record(c, i);
}

static pseq_result_t convert_record(conv_t *c, size_t i)
{
    pseq_record_info_t info;
    pseq_reader_info(c->r, i, &info);
    switch (info.kind) {
    case PSEQ_KIND_PROBE:
        return conv_probe(c, i);
    case PSEQ_KIND_VOLUME:
    case PSEQ_KIND_VOLUME_CODED:
        return conv_volume(c, i);
    case PSEQ_KIND_RAW_FRAME:
    case PSEQ_KIND_EXPOSURE_STACK:
        if (!frame_kept(c->o, info.frame)) {
            c->rep.dropped++;
            return PSEQ_OK;
        }
        return conv_copy_record(c, i);
    case PSEQ_KIND_GAP:
        return conv_gap(c, i);
    default:
        /* Session, cameras, calibration, tracking, provenance and kinds this
         * version does not know always come along. */
        return conv_copy_record(c, i);
    }
}

void pseq_convert_describe(const pseq_convert_options_t *o, char *out, size_t size)
{
    size_t n = 0;
#define ADD(...)                                                              \
    do {                                                                      \
        int k = snprintf(out + n, n < size ? size - n : 0, __VA_ARGS__);      \
        if (k > 0)                                                            \
            n += (size_t)k;                                                   \
    } while (0)
    out[0] = 0;
    ADD("codec=%s", o->codec == PSEQ_CONVERT_KEEP_CODEC ? "keep" : o->codec == PSEQ_CODEC_NONE ? "none" : "zstd");
    if (o->zstd_level)
        ADD(" level=%d", o->zstd_level);
    if (o->probe_pixel)
        ADD(" probe-pixel=%s", pseq_pixel_type_name(o->probe_pixel));
    if (o->volume_pixel)
        ADD(" volume-pixel=%s", pseq_pixel_type_name(o->volume_pixel));
    if (o->mapping)
        ADD(" mapping=%s", pseq_mapping_name(o->mapping));
    if (o->width)
        ADD(" size=%ux%u", o->width, o->height);
    if (o->spacing_m > 0)
        ADD(" spacing=%.9g", o->spacing_m);
    if (o->frame_first != INT64_MIN || o->frame_last != INT64_MAX)
        ADD(" frames=%lld:%lld", (long long)o->frame_first, (long long)o->frame_last);
    if (isfinite(o->z_first_m) || isfinite(o->z_last_m))
        ADD(" z=%.9g:%.9g", o->z_first_m, o->z_last_m);
    if (o->volume_codec != PSEQ_CONVERT_KEEP_CODEC)
        ADD(" volume-codec=%s", o->volume_codec == PSEQ_VOLUME_CODEC_WAVELET ? "wavelet" : "none");
    if (o->codec_step > 0)
        ADD(" codec-step=%.9g", o->codec_step);
    else if (o->codec_error > 0)
        ADD(" codec-error=%.9g", o->codec_error);
    if (o->codec_block)
        ADD(" codec-block=%u", o->codec_block);
    if (o->adaptive_error > 0)
        ADD(" adaptive=%.9g", o->adaptive_error);
#undef ADD
    if (n >= size && size > 0)
        out[size - 1] = 0;
}

static pseq_result_t write_provenance(conv_t *c)
{
    char options[1024], done[512], when[64], inputs[1024];
    pseq_convert_describe(c->o, options, sizeof options);
    snprintf(done, sizeof done,
             "records %llu in, %llu out (%llu copied, %llu rewritten, %llu dropped); probes %llu out; volume slices "
             "%llu in, %llu out",
             (unsigned long long)c->rep.records_in, (unsigned long long)(pseq_writer_count(c->w) + 1),
             (unsigned long long)c->rep.copied, (unsigned long long)c->rep.rewritten,
             (unsigned long long)c->rep.dropped, (unsigned long long)c->rep.probes_out,
             (unsigned long long)c->rep.slices_in, (unsigned long long)c->rep.slices_out);
    pseq_utc_now(when);
    snprintf(inputs, sizeof inputs, "%s (%llu bytes)", c->in_path, (unsigned long long)c->rep.bytes_in);
    pseq_kv_t kv[] = {
        { "tool", "pseq convert" },
        { "version", pseq_version_string() },
        { "command", c->o->command ? c->o->command : "" },
        { "options", options },
        { "inputs", inputs },
        { "done", done },
        { "time", when },
        { "input_digests", NULL }, /* provenance revision 2 (spec/format.md §6.1) */
    };
    char *digests = NULL;
    pseq_result_t rc = pseq_input_digests(&c->in_path, 1, &digests);
    kv[sizeof kv / sizeof kv[0] - 1].value = digests;
    if (rc) {
        free(digests);
        return conv_fail(c, rc, "%s: cannot read it for its digest", c->in_path);
    }
    rc = pseq_write_provenance(c->w, kv, sizeof kv / sizeof kv[0]);
    free(digests);
    return rc ? conv_fail(c, rc, "%s", pseq_writer_message(c->w)) : PSEQ_OK;
}

pseq_result_t conv_preflight(conv_t *c, double memory_bytes, double output_bytes)
{
    pseq_estimate_t e = { memory_bytes, output_bytes, c->out_path };
    const pseq_convert_options_t *o = c->o;
    return o->preflight && o->preflight(o->preflight_user, &e, c->message, PSEQ_MESSAGE_SIZE) ? PSEQ_ERR_LIMIT : PSEQ_OK;
}

/* The estimate before the output opens: records as they are, but probes
 * resampled to WxH (at most 4 float channels: decoded, resampled and
 * encoded at once); volumes that change are estimated again by
 * conv_volume, once their slices are planned. */
static pseq_result_t preflight_records(conv_t *c)
{
    const pseq_convert_options_t *o = c->o;
    double texels = (double)o->width * o->height, output = 0, memory = 0;
    for (size_t i = 0; i < pseq_reader_count(c->r); i++) {
        pseq_record_info_t info;
        pseq_reader_info(c->r, i, &info);
        if (info.kind == PSEQ_KIND_PROBE && texels > 0) {
            output += texels * 4 * sizeof(float);
            memory = fmax(memory, 3 * texels * 4 * sizeof(float) + 2.0 * info.raw_size);
        } else {
            output += (double)info.raw_size;
        }
    }
    return conv_preflight(c, memory, output);
}

static pseq_result_t check_options(conv_t *c)
{
    const pseq_convert_options_t *o = c->o;
    if (o->codec != PSEQ_CONVERT_KEEP_CODEC && o->codec != PSEQ_CODEC_NONE && o->codec != PSEQ_CODEC_ZSTD)
        return conv_fail(c, PSEQ_ERR_INVALID_ARGUMENT, "unknown codec %d", o->codec);
    if (o->probe_pixel && !pseq_pixel_type_name(o->probe_pixel))
        return conv_fail(c, PSEQ_ERR_INVALID_ARGUMENT, "unknown pixel type %u", o->probe_pixel);
    if (o->volume_pixel && o->volume_pixel != PSEQ_PIXEL_HALF && o->volume_pixel != PSEQ_PIXEL_FLOAT)
        return conv_fail(c, PSEQ_ERR_INVALID_ARGUMENT, "volume slices are half or float (for mapped lookups)");
    if (o->mapping && !pseq_mapping_name(o->mapping))
        return conv_fail(c, PSEQ_ERR_UNSUPPORTED, "unknown mapping %u", o->mapping);
    if ((o->width == 0) != (o->height == 0))
        return conv_fail(c, PSEQ_ERR_INVALID_ARGUMENT, "a size needs both width and height");
    if (!(o->spacing_m >= 0) || !isfinite(o->spacing_m))
        return conv_fail(c, PSEQ_ERR_INVALID_ARGUMENT, "spacing %g is not a positive length", o->spacing_m);
    if (o->frame_first > o->frame_last || !(o->z_first_m <= o->z_last_m))
        return conv_fail(c, PSEQ_ERR_INVALID_ARGUMENT, "the crop range is empty");
    if (o->volume_codec != PSEQ_CONVERT_KEEP_CODEC && o->volume_codec != PSEQ_CODEC_NONE &&
        o->volume_codec != PSEQ_VOLUME_CODEC_WAVELET)
        return conv_fail(c, PSEQ_ERR_INVALID_ARGUMENT, "unknown volume codec %d", o->volume_codec);
    if (!(o->codec_error >= 0 && o->codec_error < 1) || !(o->codec_step >= 0) || !isfinite(o->codec_step) ||
        o->codec_block > 4096 || !(o->adaptive_error >= 0 && o->adaptive_error < 1))
        return conv_fail(c, PSEQ_ERR_INVALID_ARGUMENT, "codec error, step, block or adaptive tolerance out of range");
    if (o->adaptive_error > 0 && o->spacing_m > 0)
        return conv_fail(c, PSEQ_ERR_INVALID_ARGUMENT, "choose a spacing or an adaptive reduction, not both");
    return PSEQ_OK;
}

/* The output must not be the input (inputs are never modified). */
static int same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

pseq_result_t pseq_convert(const char *in, const char *out, const pseq_convert_options_t *o,
                           pseq_convert_report_t *report, char message[PSEQ_MESSAGE_SIZE])
{
    conv_t c = { .o = o, .message = message, .in_path = in, .out_path = out };
    message[0] = 0;
    if (!in || !out || !o || o->size != sizeof *o)
        return conv_fail(&c, PSEQ_ERR_INVALID_ARGUMENT, "convert: bad arguments");
    pseq_result_t rc = check_options(&c);
    if (rc)
        return rc;
    if (same_file(in, out))
        return conv_fail(&c, PSEQ_ERR_INVALID_ARGUMENT, "%s: is the input; write the conversion to another file", out);
    if ((rc = pseq_reader_open(&c.r, in, NULL, PSEQ_OPEN_STREAM))) {
        conv_fail(&c, rc, "%s: %s", in, pseq_reader_message(c.r));
        pseq_reader_close(&c.r);
        return rc;
    }
    size_t n = pseq_reader_count(c.r);
    c.rep.records_in = n;
    c.rep.bytes_in = pseq_reader_file_size(c.r);
    size_t spare;
    int needs_volume = o->spacing_m > 0 || o->adaptive_error > 0 || o->volume_codec != PSEQ_CONVERT_KEEP_CODEC ||
                       o->codec_error > 0 || o->codec_step > 0;
    if (needs_volume && pseq_reader_find(c.r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &spare) &&
        pseq_reader_find(c.r, PSEQ_KIND_VOLUME_CODED, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &spare)) {
        rc = conv_fail(&c, PSEQ_ERR_NOT_FOUND, "%s: holds no probe volume (%s works on volumes)", in,
                       o->spacing_m > 0 ? "--spacing" : o->adaptive_error > 0 ? "--adaptive" : "--volume-codec");
        pseq_reader_close(&c.r);
        return rc;
    }
    if ((rc = preflight_records(&c))) {
        pseq_reader_close(&c.r);
        return rc;
    }
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.flags = o->flags & PSEQ_WRITE_OVERWRITE;
    if (o->codec != PSEQ_CONVERT_KEEP_CODEC)
        wo.codec = (uint8_t)o->codec;
    wo.zstd_level = o->zstd_level ? o->zstd_level : (o->codec == PSEQ_CODEC_ZSTD ? 3 : 1);
    if ((rc = pseq_writer_open(&c.w, out, NULL, &wo))) {
        conv_fail(&c, rc, "%s", pseq_writer_message(c.w));
    } else {
        uint64_t had = pseq_reader_count_matching(c.r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME);
        c.progress_total = n;
        for (size_t i = 0; i < n && !rc; i++) {
            c.progress_done = i;
            rc = convert_record(&c, i);
            pseq_reader_drop_pages(c.r, i);
            if (o->progress)
                o->progress(o->progress_user, i + 1, n);
        }
        if (!rc && had && c.rep.probes_out == 0)
            rc = conv_fail(&c, PSEQ_ERR_NOT_FOUND, "%s: the chosen frames and positions keep none of its %llu probes",
                           in, (unsigned long long)had);
        if (!rc && c.rep.slices_in && !c.rep.slices_out)
            rc = conv_fail(&c, PSEQ_ERR_NOT_FOUND, "%s: the chosen frames and positions keep no slice of its volume",
                           in);
        if (!rc)
            rc = write_provenance(&c);
        if (!rc && (rc = pseq_writer_finish(c.w)))
            conv_fail(&c, rc, "%s", pseq_writer_message(c.w));
        if (!rc)
            c.rep.bytes_out = pseq_writer_bytes(c.w);
    }
    c.rep.records_out = pseq_writer_count(c.w);
    pseq_writer_close(&c.w);
    pseq_reader_close(&c.r);
    if (report)
        *report = c.rep;
    return rc;
}
