/* rec_values.c — the numbers in a parsed record against spec/format.md §6:
 * what the typed layout (sizes, offsets, bounds) cannot see. Positions and
 * calibration values are finite, quaternions unit (within 10^-6, §6.6),
 * exposure times and gains positive, volume z finite and strictly
 * increasing, per-camera records name a camera (not FFFFFFFF, "no camera").
 * Run by typed_check (rec_any.c), so by pseq verify for every record. */
#include <math.h>

#include "internal.h"

#define UNIT_TOLERANCE 1e-6 /* §6.6: |q| = 1 within 10^-6 */

static int all_finite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

static int unit_quaternion(const double q[4])
{
    return all_finite(q, 4) && fabs(sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) - 1) <= UNIT_TOLERANCE;
}

static int unit_vector(const double v[3])
{
    return all_finite(v, 3) && fabs(sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) - 1) <= UNIT_TOLERANCE;
}

/* A pose (position, orientation) named by `what` ("sample 3"). */
static pseq_result_t pose_check(const char *what, size_t i, const double position[3], const double orientation[4],
                                char *msg)
{
    if (!all_finite(position, 3))
        return report(msg, PSEQ_ERR_CORRUPT, "%s %zu: position (%g, %g, %g) is not finite", what, i, position[0],
                      position[1], position[2]);
    if (!unit_quaternion(orientation))
        return report(msg, PSEQ_ERR_CORRUPT, "%s %zu: orientation (%g, %g, %g, %g) is not a unit quaternion", what, i,
                      orientation[0], orientation[1], orientation[2], orientation[3]);
    return PSEQ_OK;
}

static pseq_result_t sphere_check(const pseq_sphere_view_t *s, char *msg)
{
    double v[5] = { s->center_px[0], s->center_px[1], s->radius_px, s->radius_m, s->distance_m };
    if (!all_finite(v, 5) || !(s->rim_exclude >= 0 && s->rim_exclude < 1))
        return report(msg, PSEQ_ERR_CORRUPT,
                      "sphere view (centre %g, %g px, radius %g px, %g m, distance %g m, rim %g) is not finite or "
                      "out of range",
                      v[0], v[1], v[2], v[3], v[4], s->rim_exclude);
    return PSEQ_OK;
}

pseq_result_t values_camera(const pseq_camera_t *c, char *msg)
{
    if (c->id == PSEQ_NO_CAMERA)
        return report(msg, PSEQ_ERR_CORRUPT, "camera id FFFFFFFF is the \"no camera\" value (§6.2)");
    return PSEQ_OK;
}

pseq_result_t values_raw_frame(const pseq_raw_frame_t *f, char *msg)
{
    if (f->camera == PSEQ_NO_CAMERA)
        return report(msg, PSEQ_ERR_CORRUPT, "camera FFFFFFFF is the \"no camera\" value: a raw frame is per camera");
    if (!(isfinite(f->row_time_us) && f->row_time_us >= 0))
        return report(msg, PSEQ_ERR_CORRUPT, "row_time_us %g is not a finite time >= 0", f->row_time_us);
    return PSEQ_OK;
}

pseq_result_t values_calibration(const pseq_calibration_t *c, char *msg)
{
    for (uint32_t j = 0; j < c->exposure_count; j++) {
        const pseq_exposure_t *e = &c->exposures[j];
        if (!(isfinite(e->time_s) && e->time_s > 0 && isfinite(e->gain) && e->gain > 0 && isfinite(e->k)))
            return report(msg, PSEQ_ERR_CORRUPT, "exposure %u: time %g s, gain %g, k %g (time and gain > 0, all finite)",
                          j, e->time_s, e->gain, e->k);
    }
    if (!isfinite(c->black_level) || !isfinite(c->saturation_level))
        return report(msg, PSEQ_ERR_CORRUPT, "black level %g or saturation level %g is not finite", c->black_level,
                      c->saturation_level);
    if (!unit_quaternion(c->alignment))
        return report(msg, PSEQ_ERR_CORRUPT, "alignment (%g, %g, %g, %g) is not a unit quaternion", c->alignment[0],
                      c->alignment[1], c->alignment[2], c->alignment[3]);
    size_t plane = (size_t)c->width * c->height;
    for (size_t i = 0; c->dark && i < plane * c->exposure_count; i++)
        if (!isfinite(c->dark[i]))
            return report(msg, PSEQ_ERR_CORRUPT, "dark plane value %zu is not finite", i);
    for (size_t i = 0; c->flat && i < plane; i++)
        if (!isfinite(c->flat[i]))
            return report(msg, PSEQ_ERR_CORRUPT, "flat plane value %zu is not finite", i);
    return sphere_check(&c->sphere, msg);
}

pseq_result_t values_tracking(const pseq_tracking_t *t, char *msg)
{
    for (size_t i = 0; i < t->count; i++) {
        const pseq_tracking_sample_t *s = &t->samples[i];
        pseq_result_t rc = pose_check("sample", i, s->position, s->orientation, msg);
        if (rc)
            return rc;
        if (!(s->quality >= 0 && s->quality <= 1))
            return report(msg, PSEQ_ERR_CORRUPT, "sample %zu: quality %g is outside 0..1", i, s->quality);
    }
    return PSEQ_OK;
}

pseq_result_t values_probe(const pseq_probe_t *p, char *msg)
{
    pseq_result_t rc = pose_check("probe of frame", (size_t)p->frame, p->position, p->orientation, msg);
    if (!rc && isinf(p->axis_z))
        rc = report(msg, PSEQ_ERR_CORRUPT, "axis_z %g is neither finite nor NaN (unknown)", p->axis_z);
    return rc;
}

static pseq_result_t values_entries(const pseq_volume_t *v, int strict, char *msg)
{
    if (!all_finite(v->axis_origin, 3) || !unit_vector(v->axis_direction))
        return report(msg, PSEQ_ERR_CORRUPT, "axis origin (%g, %g, %g) or direction (%g, %g, %g) is not finite and unit",
                      v->axis_origin[0], v->axis_origin[1], v->axis_origin[2], v->axis_direction[0],
                      v->axis_direction[1], v->axis_direction[2]);
    for (uint32_t k = 0; k < v->count; k++) {
        const pseq_volume_entry_t *e = &v->entries[k];
        if (!isfinite(e->z) || (k > 0 && !(strict ? e->z > v->entries[k - 1].z : e->z >= v->entries[k - 1].z)))
            return report(msg, PSEQ_ERR_CORRUPT, "entry %u: z %g is not finite and %s the previous entry's", k, e->z,
                          strict ? "after" : "at or after");
        pseq_result_t rc = pose_check("entry", k, e->position, e->orientation, msg);
        if (rc)
            return rc;
    }
    return sphere_check(&v->sphere, msg);
}

pseq_result_t values_volume(const pseq_volume_t *v, char *msg)
{
    return values_entries(v, 1, msg);
}

pseq_result_t values_probe_set(const pseq_volume_t *v, char *msg)
{
    return values_entries(v, 0, msg);
}
