/* importer.h — existing HDR probe images into a container (`pseq import`):
 * latlong, angular (Debevec) and mirror-ball images, any format
 * OpenImageIO reads, each stored as a probe record in its source mapping
 * with the rig's pose at its time, interpolated from tracking (pose.h).
 *
 * Mirror-ball images are stored as they are, never resampled, as
 * sphere-view probes of camera 0 (spec/format.md §6.7), whatever the view
 * (inscribed or not, centred or not, orthographic or perspective). The view
 * itself (centre, radius, viewing model, distance, physical radius) goes
 * into camera 0's calibration record, exactly as for a captured rig, and
 * says how the probes' pixels map to directions and, for the
 * single-viewpoint offset, how each was seen; `pseq calibrate sphere`
 * corrects it there. */
#ifndef PSEQ_IMPORTER_H
#define PSEQ_IMPORTER_H

#include <stddef.h>
#include <stdint.h>

#include "image_sequence.h"
#include "pose.h"
#include "pseq.h"
#include "pseq_records.h"

#ifdef __cplusplus
extern "C" {
#endif


typedef struct pseq_import_options {
    size_t size;            /* sizeof(pseq_import_options_t) */
    uint32_t mapping;       /* source: PSEQ_MAP_LATLONG, PSEQ_MAP_ANGULAR or PSEQ_MAP_MIRROR_BALL */
    pseq_sphere_view_t view; /* mirror ball: radius_px 0 means inscribed in the image (centre
                                ignored); radius_m, viewing, distance_m, rim_exclude as given */
    uint32_t pixel_type;    /* of the probes: PSEQ_PIXEL_HALF or PSEQ_PIXEL_FLOAT */
    double fps;             /* images per frame number step: frame f is at start + (f − f0)/fps */
    int64_t start_time_us;  /* time of the first image on the tracking clock */
    const pseq_tracking_sample_t *tracking; /* NULL: every probe at the origin, unrotated */
    size_t tracking_count;
    pseq_pose_policy_t policy; /* when a pose may be interpolated (pseq_pose_policy_default) */
    uint32_t max_side;      /* larger images are refused before reading; 0: 16384 */
    /* Told once, naming the first image, when the images are integer
     * (8-bit PNG, JPEG): low dynamic range for a light probe. May be NULL. */
    void (*warn)(void *user, const char *message);
    void *warn_user;
} pseq_import_options_t;

/* Called after each image, e.g. for a progress line. */
typedef void (*pseq_import_progress_fn)(void *user, size_t done, size_t total);

/* Write the camera and calibration records (mirror ball), the tracking
 * samples, and one probe per image of `seq` into `w`. Stops at the first
 * bad input with `message` naming the file and frame ("a.exr: frame 3 at
 * 0.120000 s: ..."), so the caller can abandon the output: PSEQ_ERR_IO
 * (unreadable image), PSEQ_ERR_CORRUPT (wrong size, no pose for its time,
 * non-finite pixels), PSEQ_ERR_INVALID_ARGUMENT (options), or the writer's
 * code (its message then is the writer's). */
pseq_result_t pseq_import_sequence(pseq_writer_t *w, const pseq_image_sequence_t *seq,
                                   const pseq_import_options_t *options, pseq_import_progress_fn progress,
                                   void *user, char message[PSEQ_MESSAGE_SIZE]);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_IMPORTER_H */
