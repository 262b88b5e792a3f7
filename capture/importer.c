/* importer.c — image sequences into probe records (importer.h). Image files
 * are read through image_io.h (OpenImageIO); mirror balls are stored as the
 * camera saw them, never resampled (spec/format.md §6.7). */
#include "importer.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/message.h"
#include "libformat/imageio/image_io.h"
#include "pseq_mapping.h"
#include "pseq_pixel.h"

#define DEFAULT_MAX_SIDE 16384u
#define TRACKING_BLOCK 65536u /* samples per tracking record */
#define HALF_MAX 65504.0f

/* What the first image fixes for the whole sequence. */
struct geometry {
    uint32_t width, height;    /* of every source image */
    pseq_sphere_view_t view;   /* mirror ball: resolved */
    uint32_t probe_mapping;    /* what the probes are stored as */
};

static pseq_result_t check_shape(const pseq_import_options_t *o, const char *path, uint32_t w, uint32_t h,
                                 struct geometry *g, char *message)
{
    memset(g, 0, sizeof *g);
    g->width = w;
    g->height = h;
    g->probe_mapping = o->mapping;
    if (o->mapping == PSEQ_MAP_LATLONG && w != 2 * h)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s: wrong size for a latlong image: %ux%u (width must be twice the height)",
                   path, w, h);
    if (o->mapping == PSEQ_MAP_ANGULAR && w != h)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s: wrong size for an angular map: %ux%u (it must be square)", path,
                   w, h);
    if (o->mapping != PSEQ_MAP_MIRROR_BALL)
        return PSEQ_OK;
    pseq_sphere_view_t v = o->view;
    if (v.radius_px == 0) { /* inscribed */
        v.center_px[0] = w / 2.0;
        v.center_px[1] = h / 2.0;
        v.radius_px = (w < h ? w : h) / 2.0;
    }
    /* Half a pixel of slack: an outline drawn to the image's edge. */
    if (!(v.radius_px >= 2) || v.center_px[0] - v.radius_px < -0.5 || v.center_px[1] - v.radius_px < -0.5 ||
        v.center_px[0] + v.radius_px > w + 0.5 || v.center_px[1] + v.radius_px > h + 0.5)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT,
                   "%s: the sphere (centre %g,%g, radius %g px) does not lie inside the %ux%u image", path,
                   v.center_px[0], v.center_px[1], v.radius_px, w, h);
    g->view = v;
    /* Kept as the camera saw it, even when it is the mirror-ball mapping
     * already: the calibration then says how it maps, and stays the one
     * place to correct a guessed centre or radius (`pseq calibrate sphere`). */
    g->probe_mapping = PSEQ_MAP_SPHERE_VIEW;
    return PSEQ_OK;
}

/* Camera 0 and its calibration: the probes are radiance already (one
 * exposure, k = 1, no black level); the sphere view is the one given, in
 * the images' own pixels, so assembly (and `pseq calibrate sphere`) sees an
 * imported rig like a captured one. */
static pseq_result_t write_rig(pseq_writer_t *w, const struct geometry *g, int64_t first_frame, uint32_t pixel_type)
{
    pseq_camera_t cam;
    memset(&cam, 0, sizeof cam);
    cam.id = 0;
    cam.band = PSEQ_BAND_MONO;
    cam.width = g->width;
    cam.height = g->height;
    cam.bit_depth = 16; /* HDR pixels, not mantissas: the record's widest depth */
    cam.exposure_count = 1;
    snprintf(cam.name, sizeof cam.name, "imported");
    pseq_result_t rc = pseq_write_camera(w, &cam);
    if (rc)
        return rc;
    static const pseq_exposure_t radiance = { 1.0, 1.0, 1.0 };
    pseq_calibration_t c;
    memset(&c, 0, sizeof c);
    c.camera = 0;
    c.valid_from_frame = first_frame;
    c.width = g->width;
    c.height = g->height;
    c.exposure_count = 1;
    c.exposures = &radiance;
    c.black_level = 0;
    /* The largest value the probes can hold: nothing below it saturated. */
    c.saturation_level = pixel_type == PSEQ_PIXEL_HALF ? HALF_MAX : FLT_MAX;
    c.sphere = g->view;
    c.reference_camera = 0;
    c.alignment[0] = 1;
    return pseq_write_calibration(w, &c);
}

static pseq_result_t write_tracking(pseq_writer_t *w, const pseq_import_options_t *o)
{
    for (size_t i = 0; i < o->tracking_count; i += TRACKING_BLOCK) {
        size_t n = o->tracking_count - i < TRACKING_BLOCK ? o->tracking_count - i : TRACKING_BLOCK;
        pseq_result_t rc = pseq_write_tracking(w, o->tracking + i, n);
        if (rc)
            return rc;
    }
    return PSEQ_OK;
}

/* Non-finite pixels are damage, not light; half cannot hold what exceeds 65504. */
static pseq_result_t check_pixels(const float *px, uint32_t w, uint32_t h, uint32_t pixel_type, const char *path,
                                  int64_t frame, char *message)
{
    for (size_t i = 0; i < (size_t)w * h * 3; i++) {
        float v = px[i];
        if (!isfinite(v))
            return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s: frame %lld: pixel (%zu,%zu) is not finite", path,
                       (long long)frame, (i / 3) % w, (i / 3) / w);
        if (pixel_type == PSEQ_PIXEL_HALF && fabsf(v) > HALF_MAX)
            return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT,
                       "%s: frame %lld: pixel (%zu,%zu) is %g, beyond half precision's 65504 (use --pixel float)", path,
                       (long long)frame, (i / 3) % w, (i / 3) / w, (double)v);
    }
    return PSEQ_OK;
}

static pseq_result_t import_one(pseq_writer_t *w, const pseq_import_options_t *o, const struct geometry *g,
                                const pseq_image_file_t *file, int64_t frame0, const pseq_raster_t *img,
                                char *message)
{
    int64_t t = o->start_time_us + llround((double)(file->frame - frame0) * 1e6 / o->fps);
    pseq_pose_t pose = { { 0, 0, 0 }, { 1, 0, 0, 0 }, 1 };
    if (o->tracking) {
        char why[PSEQ_MESSAGE_SIZE];
        if (pseq_pose_at(o->tracking, o->tracking_count, t, &o->policy, &pose, why) != PSEQ_OK)
            return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s: frame %lld at %.6f s: no pose: %s", file->path,
                       (long long)file->frame, (double)t * 1e-6, why);
    }
    const float *px = img->pixels;
    uint32_t pw = img->width, ph = img->height;
    pseq_result_t rc = check_pixels(px, pw, ph, o->pixel_type, file->path, file->frame, message);
    size_t count = (size_t)pw * ph;
    void *encoded = NULL;
    if (!rc) {
        encoded = malloc(pseq_pixel_bytes(o->pixel_type, 3, count));
        if (!encoded)
            rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory", file->path);
        else if ((rc = pseq_pixels_encode(o->pixel_type, 3, px, count, encoded)))
            pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: encoding pixels: %s", file->path, pseq_strerror(rc));
    }
    if (!rc) {
        pseq_probe_t p;
        memset(&p, 0, sizeof p);
        p.frame = file->frame;
        p.time_us = t;
        /* A camera's view names the camera whose calibration resolves it. */
        p.camera = g->probe_mapping == PSEQ_MAP_SPHERE_VIEW ? 0 : PSEQ_NO_CAMERA;
        p.mapping = g->probe_mapping;
        p.width = pw;
        p.height = ph;
        p.channels = 3;
        p.pixel_type = o->pixel_type;
        memcpy(p.position, pose.position, sizeof p.position);
        memcpy(p.orientation, pose.orientation, sizeof p.orientation);
        p.axis_z = NAN;
        p.pixels = encoded;
        if ((rc = pseq_write_probe(w, &p)))
            pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s", pseq_writer_message(w));
    }
    free(encoded);
    return rc;
}

pseq_result_t pseq_import_sequence(pseq_writer_t *w, const pseq_image_sequence_t *seq,
                                   const pseq_import_options_t *o, pseq_import_progress_fn progress, void *user,
                                   char message[PSEQ_MESSAGE_SIZE])
{
    if (!w || !seq || seq->count == 0 || !o || o->size != sizeof *o)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "nothing to import");
    if (o->mapping != PSEQ_MAP_LATLONG && o->mapping != PSEQ_MAP_ANGULAR && o->mapping != PSEQ_MAP_MIRROR_BALL)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "images can be latlong, angular or mirror-ball");
    if (o->pixel_type != PSEQ_PIXEL_HALF && o->pixel_type != PSEQ_PIXEL_FLOAT)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "probes are stored as half or float");
    if (!(o->fps > 0) || !isfinite(o->fps) || (o->tracking && o->tracking_count == 0))
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "the image rate must be positive");
    if (o->mapping == PSEQ_MAP_MIRROR_BALL &&
        (!(o->view.radius_m > 0) || o->view.viewing > PSEQ_VIEW_PERSPECTIVE ||
         (o->view.viewing == PSEQ_VIEW_PERSPECTIVE && !(o->view.distance_m > o->view.radius_m))))
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT,
                   "a mirror ball needs its physical radius, and perspective views a distance beyond it");
    uint32_t max_side = o->max_side ? o->max_side : DEFAULT_MAX_SIDE;
    struct geometry g;
    pseq_result_t rc = PSEQ_OK;
    int64_t frame0 = seq->files[0].frame;
    for (size_t i = 0; i < seq->count && !rc; i++) {
        const pseq_image_file_t *file = &seq->files[i];
        pseq_raster_t img;
        pseq_raster_source_t src;
        char why[512];
        if ((rc = pseq_raster_read_source(file->path, 3, max_side, &img, &src, why))) {
            pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s", why); /* names the file */
            break;
        }
        if (i == 0 && src.integer_bits && o->warn) {
            char note[512];
            snprintf(note, sizeof note,
                     "%s: %u-bit integer pixels: low dynamic range, highlights clipped at the top code%s; a light "
                     "probe wants an HDR image (EXR, .hdr)",
                     file->path, src.integer_bits, src.srgb_decoded ? ", sRGB decoded to linear" : "");
            o->warn(o->warn_user, note);
        }
        if (i == 0) {
            rc = check_shape(o, file->path, img.width, img.height, &g, message);
            if (!rc && o->mapping == PSEQ_MAP_MIRROR_BALL && (rc = write_rig(w, &g, frame0, o->pixel_type)))
                pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s", pseq_writer_message(w));
            if (!rc && (rc = write_tracking(w, o)))
                pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s", pseq_writer_message(w));
        } else if (img.width != g.width || img.height != g.height) {
            rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "%s: frame %lld: wrong size %ux%u; the sequence's images are %ux%u (%s)",
                     file->path, (long long)file->frame, img.width, img.height, g.width, g.height,
                     seq->files[0].path);
        }
        if (!rc)
            rc = import_one(w, o, &g, file, frame0, &img, message);
        pseq_raster_free(&img);
        if (!rc && progress)
            progress(user, i + 1, seq->count);
    }
    return rc;
}
