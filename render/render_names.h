/* render_names.h — the file names `pseq render` gives a frame's images
 * (spec/scene.md §8), one copy for the render command and the farm that
 * plans its pieces: OUT[.NNNN][.tileI-of-N].exr and OUT[.NNNN].png. */
#ifndef PSEQ_TOOLS_RENDER_NAMES_H
#define PSEQ_TOOLS_RENDER_NAMES_H

#include <stdint.h>

/* The EXR and PNG of `frame` of the render whose output is `out` (".NNNN"
 * only when `animated`), both PATH_MAX. With `tiles` (non-zero) the EXR of
 * band `tile` of `tiles`, and png "" (bands have no PNG). */
void render_frame_paths(const char *out, int animated, int64_t frame, long long tile, long long tiles, char *exr,
                        char *png);

#endif /* PSEQ_TOOLS_RENDER_NAMES_H */
