/* render_names.c — see render_names.h. */
#include <limits.h>
#include <stdio.h>

#include "render_names.h"
#include "render_output.h"

void render_frame_paths(const char *out, int animated, int64_t frame, long long tile, long long tiles, char *exr,
                        char *png)
{
    char suffix[96] = "";
    if (animated)
        snprintf(suffix, sizeof suffix, ".%04lld", (long long)frame);
    char base[PATH_MAX - 64];
    sibling_path(out, suffix, "", base, sizeof base);
    if (tiles) {
        snprintf(exr, PATH_MAX, "%s.tile%lld-of-%lld.exr", base, tile, tiles);
        png[0] = 0;
    } else {
        snprintf(exr, PATH_MAX, "%s.exr", base);
        snprintf(png, PATH_MAX, "%s.png", base);
    }
}
