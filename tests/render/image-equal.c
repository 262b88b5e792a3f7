/* image-equal.c — exit 0 when two image files hold bit-identical pixels
 * (same size, channels and float values), 1 otherwise: the CLI tests'
 * check that tiles and frame ranges assemble exactly. File metadata such
 * as OpenImageIO's capture date may differ. */
#include <stdio.h>
#include <string.h>

#include "libformat/imageio/image_io.h"

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: image-equal A B\n");
        return 2;
    }
    pseq_raster_t a, b;
    char msg[512];
    if (pseq_raster_read(argv[1], 0, 65536, &a, msg) || pseq_raster_read(argv[2], 0, 65536, &b, msg)) {
        fprintf(stderr, "image-equal: %s\n", msg);
        return 2;
    }
    int same = a.width == b.width && a.height == b.height && a.channels == b.channels &&
               memcmp(a.pixels, b.pixels, sizeof(float) * a.width * a.height * a.channels) == 0;
    if (!same)
        fprintf(stderr, "image-equal: %s and %s differ\n", argv[1], argv[2]);
    pseq_raster_free(&a);
    pseq_raster_free(&b);
    return same ? 0 : 1;
}
