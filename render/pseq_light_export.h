/* pseq_light_export.h — a probe volume's light split for renderers that
 * cannot call environment1D (Blender's Cycles without OSL, tools/blender/):
 * the compact near sources triangulated from the probes (env_sources.c,
 * spec/environment1d.md §7.2) as point lights with a colour and a radiant
 * intensity, and the far field — the probes with those sources' images
 * taken out — as one environment map.
 *
 * Everything is in the volume's own world frame (identity placement),
 * y up, metres; radiance in the volume's units.
 *
 * Ownership: the caller allocates every output; the volume is borrowed.
 */
#ifndef PSEQ_LIGHT_EXPORT_H
#define PSEQ_LIGHT_EXPORT_H

#include <stddef.h>
#include <stdint.h>

#include "pseq_env.h"
#include "pseq_light.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct pseq_exported_source {
    double position[3];        /* world metres (the triangulated point) */
    double angular_radius_rad; /* as the probes see it (env_sources.c) */
    double radius_m;           /* angular radius × median distance from the probes that see it */
    double intensity[3];       /* radiant intensity, radiance × m² (∫ (L − far field) dω · d²),
                                  the median over the probes that see it (by luminance) */
    uint32_t seen_by;          /* slices that see it (its added light above 1/4 of the most) */
    double distance_m;         /* median distance from those probes' viewpoints */
} pseq_exported_source_t;

/* Find up to `max` (≤ PSEQ_LIGHT_MAX_SOURCES) compact sources of volume `v`
 * and measure each (above). *found may be 0: a volume without compact near
 * sources. PSEQ_ERR_OUT_OF_MEMORY, PSEQ_ERR_UNSUPPORTED for pixels that
 * cannot be decoded, PSEQ_ERR_INVALID_ARGUMENT for max 0. */
pseq_result_t pseq_light_export_sources(const pseq_env_volume_t *v, pseq_exported_source_t *out, size_t max,
                                        size_t *found);

/* The far field as a latlong map, width × height, OpenEXR orientation
 * (spec/conventions.md §4), float RGB, row 0 at the top, caller-allocated:
 * for each direction the mean over the slices in which no source's image
 * covers it (as seen from that slice's viewpoint, radius plus two texels),
 * or, where every slice sees a source there, the darkest slice.
 * PSEQ_ERR_INVALID_ARGUMENT for a zero size. */
pseq_result_t pseq_light_export_far_field(const pseq_env_volume_t *v, const pseq_exported_source_t *sources,
                                          size_t count, uint32_t width, uint32_t height, float *rgb);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_LIGHT_EXPORT_H */
