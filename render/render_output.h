/* render_output.h — writing renders (spec/scene.md §8): the radiance as a
 * float RGBA EXR and a tone-mapped PNG beside it; side-by-side sheets and
 * error heat maps for the Fig. 9 and Fig. 7 commands. Files appear only
 * when complete (image_io writes a temporary name and renames). */
#ifndef PSEQ_RENDER_OUTPUT_H
#define PSEQ_RENDER_OUTPUT_H

#include <stddef.h>
#include <stdint.h>

#include "libformat/imageio/image_io.h"
#include "pseq.h"

enum { TONEMAP_CLAMP = 0, TONEMAP_REINHARD = 1, TONEMAP_FILMIC = 2 };

/* Display values in [0,1] (linear, before sRGB encoding) of radiance x
 * after `exposure` stops. */
void tonemap_rgb(const float in[3], double exposure, int tonemap, float out[3]);

/* Write rgba [h][w][4] as `exr_path` (float RGBA, with `attributes[count]`
 * in its header) and, when png_path is not NULL, a tone-mapped RGB PNG. On
 * failure `message` (512) names the file. */
pseq_result_t write_render(const char *exr_path, const char *png_path, const float *rgba, uint32_t w, uint32_t h,
                           double exposure, int tonemap, const pseq_raster_attribute_t *attributes, size_t count,
                           char message[512]);

/* A blue–red heat map of relative error: value 0 → dark blue, `scale` → red. */
void heat_rgb(double value, double scale, float out[3]);

/* Relative RMSE of a against reference b over RGB (alpha ignored):
 * sqrt(Σ (a − b)²) / sqrt(Σ b²). */
double relative_rmse(const float *a, const float *b, size_t pixels);

/* "dir/name.exr" → "dir/name" + suffix + ".png" into out (PATH_MAX). */
void sibling_path(const char *exr_path, const char *suffix, const char *ext, char *out, size_t size);

#endif /* PSEQ_RENDER_OUTPUT_H */
