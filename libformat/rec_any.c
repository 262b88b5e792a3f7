/* rec_any.c — checking any record against its kind's typed layout, and its
 * header against its payload (spec/format.md §6, §11). */
#include <assert.h>
#include <stddef.h>

#include "internal.h"

/* The file layout of these arrays is the C layout (§6): used in place. */
static_assert(sizeof(pseq_exposure_t) == 24, "exposure table entry is 24 bytes");
static_assert(sizeof(pseq_tracking_sample_t) == 80, "tracking sample is 80 bytes");
static_assert(offsetof(pseq_tracking_sample_t, orientation) == 40, "tracking sample layout");
static_assert(sizeof(pseq_volume_entry_t) == 72, "volume entry is 72 bytes");
static_assert(offsetof(pseq_volume_entry_t, orientation) == 40, "volume entry layout");
static_assert(sizeof(pseq_volume_block_t) == 32, "volume block entry is 32 bytes");

pseq_result_t kv_check(const pseq_payload_t *p, uint32_t max_items);

static pseq_result_t side_ok(const pseq_context_t *ctx, uint32_t w, uint32_t h)
{
    return w <= ctx->max_image_side && h <= ctx->max_image_side ? PSEQ_OK : PSEQ_ERR_LIMIT;
}

pseq_result_t typed_check(uint16_t kind, const record_header_t *h, const pseq_payload_t *p, const pseq_context_t *ctx,
                          char *msg)
{
    pseq_result_t rc = PSEQ_OK;
    uint32_t camera = PSEQ_NO_CAMERA;
    int64_t frame = PSEQ_NO_FRAME, time_us = 0;
    int check_time = 0;
    switch (kind) {
    case PSEQ_KIND_SESSION:
    case PSEQ_KIND_PROVENANCE:
        rc = kv_check(p, ctx->max_items);
        break;
    case PSEQ_KIND_CAMERA: {
        pseq_camera_t c;
        if (!(rc = pseq_parse_camera(p, &c)) && !(rc = side_ok(ctx, c.width, c.height))) {
            if ((rc = values_camera(&c, msg)))
                return rc;
            camera = c.id;
        }
        break;
    }
    case PSEQ_KIND_CALIBRATION: {
        pseq_calibration_t c;
        if (!(rc = pseq_parse_calibration(p, &c)) && !(rc = side_ok(ctx, c.width, c.height))) {
            if ((rc = values_calibration(&c, msg)))
                return rc;
            camera = c.camera;
            frame = c.valid_from_frame;
        }
        break;
    }
    case PSEQ_KIND_RAW_FRAME: {
        pseq_raw_frame_t f;
        if (!(rc = pseq_parse_raw_frame(p, &f)) && !(rc = side_ok(ctx, f.width, f.height))) {
            if ((rc = values_raw_frame(&f, msg)))
                return rc;
            camera = f.camera;
            frame = f.frame;
            time_us = f.time_us;
            check_time = 1;
            /* Every exponent must name one of the N exposures. */
            size_t stride = pseq_exponent_stride(f.width, f.exponent_bits);
            for (uint32_t y = 0; y < f.height && !rc; y++) {
                const uint8_t *row = f.exponent + (size_t)y * stride;
                for (uint32_t x = 0; x < f.width; x++)
                    if (pseq_exponent_at(row, x, f.exponent_bits) >= f.exposure_count) {
                        rc = report(msg, PSEQ_ERR_CORRUPT, "pixel (%u, %u): exponent %u, but there are %u exposures",
                                    x, y, pseq_exponent_at(row, x, f.exponent_bits), f.exposure_count);
                        return rc;
                    }
                if (f.exponent_bits == 4 && (f.width & 1u) && (row[stride - 1] >> 4))
                    return report(msg, PSEQ_ERR_CORRUPT, "row %u: the unused nibble is not zero", y);
            }
        }
        break;
    }
    case PSEQ_KIND_EXPOSURE_STACK: {
        pseq_exposure_stack_t s;
        if (!(rc = pseq_parse_exposure_stack(p, &s)) && !(rc = side_ok(ctx, s.width, s.height))) {
            camera = s.camera;
            frame = s.frame;
            time_us = s.time_us;
            check_time = 1;
        }
        break;
    }
    case PSEQ_KIND_TRACKING: {
        pseq_tracking_t t;
        if (!(rc = pseq_parse_tracking(p, &t))) {
            if (t.count > ctx->max_items)
                rc = PSEQ_ERR_LIMIT;
            frame = t.samples[0].frame;
            time_us = t.samples[0].time_us;
            check_time = 1;
            for (size_t i = 1; i < t.count && !rc; i++)
                if (t.samples[i].time_us < t.samples[i - 1].time_us)
                    return report(msg, PSEQ_ERR_CORRUPT, "sample %zu goes back in time", i);
            if (!rc && (rc = values_tracking(&t, msg)))
                return rc;
        }
        break;
    }
    case PSEQ_KIND_TRACKING_UNCERTAINTY: {
        pseq_tracking_uncertainty_list_t t;
        if (!(rc = pseq_parse_tracking_uncertainty(p, &t))) {
            if (t.count > ctx->max_items)
                rc = PSEQ_ERR_LIMIT;
            frame = t.samples[0].frame;
            time_us = t.samples[0].time_us;
            check_time = 1;
            if (!rc && (rc = values_tracking_uncertainty(&t, msg)))
                return rc;
        }
        break;
    }
    case PSEQ_KIND_PROBE: {
        pseq_probe_t pr;
        if (!(rc = pseq_parse_probe(p, &pr)) && !(rc = side_ok(ctx, pr.width, pr.height))) {
            if ((rc = values_probe(&pr, msg)))
                return rc;
            camera = pr.camera;
            frame = pr.frame;
            time_us = pr.time_us;
            check_time = 1;
        }
        break;
    }
    case PSEQ_KIND_VOLUME: {
        pseq_volume_t v;
        if (!(rc = pseq_parse_volume(p, &v)) && !(rc = side_ok(ctx, v.width, v.height)) && (rc = values_volume(&v, msg)))
            return rc;
        break;
    }
    case PSEQ_KIND_PROBE_SET: {
        pseq_probe_set_t v;
        if (!(rc = pseq_parse_probe_set(p, &v)) && !(rc = side_ok(ctx, v.width, v.height)) &&
            (rc = values_probe_set(&v, msg)))
            return rc;
        break;
    }
    case PSEQ_KIND_VOLUME_CODED: {
        pseq_volume_coded_t v;
        if (!(rc = pseq_parse_volume_coded(p, &v)) && !(rc = side_ok(ctx, v.volume.width, v.volume.height)) &&
            (rc = values_volume(&v.volume, msg)))
            return rc;
        break;
    }
    case PSEQ_KIND_LIGHT_TABLES: {
        pseq_light_tables_t t;
        if (!(rc = pseq_parse_light_tables(p, &t)) && !(rc = side_ok(ctx, t.nu, t.nv)) &&
            !(rc = t.count > ctx->max_items ? PSEQ_ERR_LIMIT : PSEQ_OK) && (rc = values_light_tables(&t, msg)))
            return rc;
        break;
    }
    case PSEQ_KIND_GAP: {
        pseq_gap_t g;
        if (!(rc = pseq_parse_gap(p, &g))) {
            camera = g.camera;
            frame = g.first_frame;
            time_us = g.time_us;
            check_time = 1;
        }
        break;
    }
    case PSEQ_KIND_INDEX:
        return rc;
    default:
        return PSEQ_OK; /* unknown kinds: skipped (§12) */
    }
    if (rc)
        return report(msg, rc, rc == PSEQ_ERR_LIMIT ? "sizes exceed the reader's limits" : "payload layout is invalid");
    if (h && (h->camera != camera || h->frame != frame || (check_time && h->time_us != time_us)))
        return report(msg, PSEQ_ERR_CORRUPT, "record header (camera, frame, time) disagrees with the payload");
    return PSEQ_OK;
}

pseq_result_t pseq_parse_any(uint16_t kind, const pseq_payload_t *p, const pseq_init_t *limits)
{
    pseq_context_t ctx;
    pseq_result_t rc = context_init(&ctx, limits);
    if (rc || !p)
        return rc ? rc : PSEQ_ERR_INVALID_ARGUMENT;
    char msg[PSEQ_MESSAGE_SIZE];
    /* Without a header there is nothing to cross-check. */
    return typed_check(kind, NULL, p, &ctx, msg);
}
