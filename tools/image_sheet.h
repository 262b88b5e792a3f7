/* image_sheet.h — a labelled grid of images drawn with cairo and written
 * as PNG (via a temporary name and a rename): the side-by-side figures of
 * `pseq fig9` and `pseq fig7`. */
#ifndef PSEQ_TOOLS_IMAGE_SHEET_H
#define PSEQ_TOOLS_IMAGE_SHEET_H

#include <stdint.h>

#include "pseq.h"

typedef struct sheet_cell {
    const float *rgb;  /* [h][w][3] display values in [0,1] (linear; sRGB-encoded here), or NULL: empty */
    const char *label; /* drawn under the image */
} sheet_cell_t;

/* Draw cols × rows cells of w × h pixels each (row-major) with a title line
 * and write `png_path`. On failure `message` (512) names the file. */
pseq_result_t sheet_write(const char *png_path, const char *title, const sheet_cell_t *cells, int cols, int rows,
                          uint32_t w, uint32_t h, char message[512]);

#endif /* PSEQ_TOOLS_IMAGE_SHEET_H */
