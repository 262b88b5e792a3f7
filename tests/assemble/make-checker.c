/* make-checker.c — write a checkered latlong environment (OpenEXR) for the
 * calibration tests: a room of squares, structured in every direction, as a
 * calibration target is. make-checker OUT.exr [CELLS] */
#include <stdio.h>
#include <stdlib.h>

#include "libformat/imageio/image_io.h"

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: make-checker OUT.exr [CELLS]\n");
        return 2;
    }
    int cells = argc > 2 ? atoi(argv[2]) : 32;
    pseq_raster_t img = { 1024, 512, 3, NULL };
    img.pixels = malloc((size_t)img.width * img.height * 3 * sizeof *img.pixels);
    if (!img.pixels || cells < 1)
        return 1;
    for (uint32_t y = 0; y < img.height; y++)
        for (uint32_t x = 0; x < img.width; x++) {
            int on = ((x * cells / img.width) + (y * cells / 2 / img.height)) & 1;
            for (int c = 0; c < 3; c++)
                img.pixels[3 * ((size_t)y * img.width + x) + (size_t)c] = on ? 1.0f : 0.05f;
        }
    char message[512];
    if (pseq_raster_write(argv[1], &img, PSEQ_RASTER_HALF, message)) {
        fprintf(stderr, "make-checker: %s\n", message);
        return 1;
    }
    free(img.pixels);
    return 0;
}
