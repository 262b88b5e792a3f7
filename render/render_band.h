/* render_band.h — what a band of `pseq render --tile I/N` was rendered with,
 * kept as string attributes in the band's EXR header (spec/scene.md §8),
 * so that `--assemble N` joins only bands of one and the same render: a
 * pixel depends on the scene, the light, the frame, the seed, the sample
 * count and its place, and bands differing in any of these join without a
 * visible seam into an image no render gives. */
#ifndef PSEQ_RENDER_BAND_H
#define PSEQ_RENDER_BAND_H

#include <stdint.h>

#include "libformat/imageio/image_io.h"
#include "scene_file.h"

/* pseq:seed, pseq:samples, pseq:maxDepth, pseq:mode, pseq:scene,
 * pseq:volume (what was rendered: bands agree with each other in these),
 * then pseq:frame, pseq:imageSize, pseq:tile (the band's place: it agrees
 * with the assembling command). */
enum { BAND_RENDERED = 6, BAND_ATTRIBUTES = 9 };

typedef struct band_meta {
    pseq_raster_attribute_t attribute[BAND_ATTRIBUTES];
} band_meta_t;

/* The attributes of band `tile` of `tiles` of frame `frame` of a render of
 * `sf` (its render options, light mode and scene camera as overridden) at
 * width × height. */
void band_meta_fill(band_meta_t *m, const scene_file_t *sf, int64_t frame, uint32_t width, uint32_t height,
                    long long tile, long long tiles);

/* The names only, values empty: what pseq_raster_read_attributes fills. */
void band_meta_names(band_meta_t *m);

/* Check `got`, read from band file `path`, against `want`: the attributes
 * of the assembling command's render (for the band's place) and of the
 * first band `first_path` (for what was rendered; NULL when `path` is the
 * first band). Returns 0, or -1 with one line in `message` (512) naming
 * the file and the differing or missing value. */
int band_meta_check(const band_meta_t *got, const char *path, const band_meta_t *want, const band_meta_t *first,
                    const char *first_path, char message[512]);

#endif /* PSEQ_RENDER_BAND_H */
