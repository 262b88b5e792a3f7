/* probe_remap.h — resampling one probe into another mapping or size,
 * area-correctly, with the shared resampler of pseq_image.h; used by the
 * exporters and converters of libpseq-export. Not installed. */
#ifndef PSEQ_PROBE_REMAP_H
#define PSEQ_PROBE_REMAP_H

#include "pseq_records.h"

/* Resample `src` (whose pixels, as floats [height][width][channels], are
 * `src_pixels`) into the mapping and size of `dst` (channels are src's); a
 * sphere-view source maps through `view` (pseq_probe_sphere_view; NULL for
 * the other mappings), and no destination is a sphere view;
 * with sample_border a latlong destination gets OpenEXR's LatLongMap pixel
 * centres. `out` holds dst width·height·channels floats (caller allocates).
 * Rows are shared among threads. */
pseq_result_t probe_remap(const pseq_probe_t *src, const float *src_pixels, const pseq_sphere_view_t *view,
                          const pseq_probe_t *dst, int sample_border, float *out);

/* The camera field of a probe resampled out of `src` into `dst_mapping`
 * (spec/format.md §6.7): a sphere-view probe is its camera's own image; what
 * is resampled out of it into another mapping is no longer that image and
 * names no camera (PSEQ_NO_CAMERA). Other probes keep theirs. */
uint32_t probe_remap_camera(const pseq_probe_t *src, uint32_t dst_mapping);

#endif /* PSEQ_PROBE_REMAP_H */
