/* render_band.c — see render_band.h. */
#include <stdio.h>
#include <string.h>

#include "render_band.h"

static const char *const names[BAND_ATTRIBUTES] = {
    "pseq:seed",  "pseq:samples", "pseq:maxDepth",  "pseq:mode", "pseq:scene",
    "pseq:volume", "pseq:frame",   "pseq:imageSize", "pseq:tile",
};

void band_meta_names(band_meta_t *m)
{
    memset(m, 0, sizeof *m);
    for (int i = 0; i < BAND_ATTRIBUTES; i++)
        m->attribute[i].name = names[i];
}

void band_meta_fill(band_meta_t *m, const scene_file_t *sf, int64_t frame, uint32_t width, uint32_t height,
                    long long tile, long long tiles)
{
    band_meta_names(m);
    pseq_raster_attribute_t *a = m->attribute;
    snprintf(a[0].value, sizeof a[0].value, "%llu", (unsigned long long)sf->render.seed);
    snprintf(a[1].value, sizeof a[1].value, "%u", sf->render.samples);
    snprintf(a[2].value, sizeof a[2].value, "%u", sf->render.max_depth);
    snprintf(a[3].value, sizeof a[3].value, "%s", sf->lightfield ? "lightfield" : pseq_env_mode_name(sf->light.mode));
    /* the scene by its bytes, the volume by its record's stored checksum
     * (spec/format.md §3): neither needs more than the file's header read */
    snprintf(a[4].value, sizeof a[4].value, "xxh3-64:%016llx", (unsigned long long)sf->bytes_hash);
    snprintf(a[5].value, sizeof a[5].value, "xxh3-64:%016llx",
             (unsigned long long)pseq_env_volume_payload_hash(sf->volume));
    snprintf(a[6].value, sizeof a[6].value, "%lld", (long long)frame);
    snprintf(a[7].value, sizeof a[7].value, "%ux%u", width, height);
    snprintf(a[8].value, sizeof a[8].value, "%lld/%lld", tile, tiles);
}

int band_meta_check(const band_meta_t *got, const char *path, const band_meta_t *want, const band_meta_t *first,
                    const char *first_path, char message[512])
{
    for (int i = 0; i < BAND_ATTRIBUTES; i++) {
        const char *name = names[i], *value = got->attribute[i].value;
        if (!value[0]) {
            snprintf(message, 512, "%s: no %s in its header: not a band of pseq render --tile (or of an older pseq)",
                     path, name);
            return -1;
        }
        if (i < BAND_RENDERED) {
            if (first && strcmp(value, first->attribute[i].value)) {
                snprintf(message, 512, "%s: %s is %s, but %s has %s: the bands are of different renders", path,
                         name, value, first_path, first->attribute[i].value);
                return -1;
            }
        } else if (strcmp(value, want->attribute[i].value)) {
            snprintf(message, 512, "%s: %s is %s, but this assembly expects %s", path, name, value,
                     want->attribute[i].value);
            return -1;
        }
    }
    return 0;
}
