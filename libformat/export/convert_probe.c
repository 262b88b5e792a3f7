/* convert_probe.c — probe records in `pseq convert`: cropped by frame and
 * axis position, copied when nothing about them changes, else decoded,
 * resampled (area-correct, probe_remap.h) and stored in the new pixel type. */
#include <math.h>
#include <stdio.h>

#include "convert_internal.h"
#include "probe_remap.h"
#include "pseq_pixel.h"
#include "pseq_probes.h"

static pseq_result_t rewrite(conv_t *c, size_t i, const pseq_probe_t *p)
{
    const pseq_convert_options_t *o = c->o;
    pseq_probe_t q = *p;
    conv_geometry(o, p->mapping, p->width, p->height, &q.mapping, &q.width, &q.height);
    if (q.mapping == PSEQ_MAP_SPHERE_VIEW && (q.width != p->width || q.height != p->height))
        return conv_fail(c, PSEQ_ERR_UNSUPPORTED,
                         "%s: probe of frame %lld is camera %u's own view of the mirror sphere: it is kept as it is, "
                         "or converted into another mapping (--mapping), not resized", c->in_path,
                         (long long)p->frame, p->camera);
    q.camera = probe_remap_camera(p, q.mapping);
    /* Ground truth keeps its pixels: it is there to be compared against. */
    if (o->probe_pixel && !(p->flags & PSEQ_PROBE_GROUND_TRUTH))
        q.pixel_type = o->probe_pixel;
    if ((q.pixel_type == PSEQ_PIXEL_RGB9E5 || q.pixel_type == PSEQ_PIXEL_RGBE) && q.channels != 3)
        return conv_fail(c, PSEQ_ERR_INVALID_ARGUMENT, "%s: probe of frame %lld has %u channel(s); %s needs 3",
                         c->in_path, (long long)p->frame, p->channels, pseq_pixel_type_name(q.pixel_type));
    size_t in_n = (size_t)p->width * p->height, out_n = (size_t)q.width * q.height;
    scratch_t decoded = { 0 }, remapped = { 0 }, encoded = { 0 };
    pseq_result_t rc = scratch_reserve(&decoded, in_n * p->channels * sizeof(float));
    int remap = q.mapping != p->mapping || q.width != p->width || q.height != p->height;
    if (!rc && remap)
        rc = scratch_reserve(&remapped, out_n * q.channels * sizeof(float));
    if (!rc)
        rc = scratch_reserve(&encoded, pseq_pixel_bytes(q.pixel_type, q.channels, out_n));
    if (rc) {
        conv_fail(c, rc, "%s: out of memory for a probe of %ux%u", c->in_path, p->width, p->height);
        goto done;
    }
    float *values = decoded.data;
    if ((rc = pseq_probe_pixels_float(p, values))) {
        conv_fail(c, rc, "%s: probe record %zu: %s", c->in_path, i, pseq_strerror(rc));
        goto done;
    }
    if (remap) {
        pseq_sphere_view_t view;
        if (p->mapping == PSEQ_MAP_SPHERE_VIEW && (rc = pseq_probe_sphere_view(c->r, p, &view))) {
            conv_fail(c, rc, "%s: probe of frame %lld: no calibration of camera %u says how it maps (its view of "
                      "the sphere)", c->in_path, (long long)p->frame, p->camera);
            goto done;
        }
        if ((rc = probe_remap(p, values, p->mapping == PSEQ_MAP_SPHERE_VIEW ? &view : NULL, &q, 0,
                              remapped.data))) {
            conv_fail(c, rc, "%s: probe of frame %lld: resampling: %s", c->in_path, (long long)p->frame,
                      pseq_strerror(rc));
            goto done;
        }
        values = remapped.data;
    }
    if ((rc = pseq_pixels_encode(q.pixel_type, q.channels, values, out_n, encoded.data))) {
        conv_fail(c, rc, "%s: probe of frame %lld: encoding: %s", c->in_path, (long long)p->frame, pseq_strerror(rc));
        goto done;
    }
    q.pixels = encoded.data;
    rc = pseq_writer_set_codec(c->w, conv_codec_for(c, i), 0);
    if (!rc)
        rc = pseq_write_probe(c->w, &q);
    if (rc)
        conv_fail(c, rc, "%s: %s", c->out_path, pseq_writer_message(c->w));
    else
        c->rep.rewritten++;
done:
    scratch_free(&decoded);
    scratch_free(&remapped);
    scratch_free(&encoded);
    return rc;
}

pseq_result_t conv_probe(conv_t *c, size_t i)
{
    const pseq_convert_options_t *o = c->o;
    pseq_record_info_t info;
    pseq_reader_info(c->r, i, &info);
    if (info.frame < o->frame_first || info.frame > o->frame_last) {
        c->rep.dropped++;
        return PSEQ_OK;
    }
    pseq_payload_t payload;
    pseq_probe_t p;
    pseq_result_t rc = pseq_reader_load(c->r, i, &payload);
    if (rc)
        return conv_fail(c, rc, "%s: %s", c->in_path, pseq_reader_message(c->r));
    if ((rc = pseq_parse_probe(&payload, &p))) {
        pseq_payload_release(c->r, &payload);
        return conv_fail(c, rc, "%s: probe record %zu: %s", c->in_path, i, pseq_strerror(rc));
    }
    int z_cropped = isfinite(o->z_first_m) || isfinite(o->z_last_m);
    if (z_cropped && !(p.axis_z >= o->z_first_m && p.axis_z <= o->z_last_m)) {
        c->rep.dropped++; /* also probes whose position along the axis is unknown */
    } else {
        c->rep.pixel_bytes += pseq_pixel_bytes(p.pixel_type, p.channels, (uint64_t)p.width * p.height);
        c->rep.probes_out++;
        int truth = (p.flags & PSEQ_PROBE_GROUND_TRUTH) != 0;
        int changes = (o->probe_pixel && o->probe_pixel != p.pixel_type && !truth) ||
                      conv_changes_geometry(o, p.mapping, p.width, p.height);
        rc = changes ? rewrite(c, i, &p) : conv_copy_record(c, i);
    }
    pseq_payload_release(c->r, &payload);
    return rc;
}
