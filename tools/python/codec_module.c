/* codec_module.c — the decoder of volume-coded records (libpseq-export's
 * wavelet codec, pseq_codec.h) as a small module for the Python package,
 * which loads it with ctypes: libpseq-export is not installed, and a coded
 * volume cannot be mapped, so the package decodes it into an array it owns.
 * Bitstream: spec/format.md §6.10.1. */
#include <stdio.h>

#include "pseq_codec.h"
#include "pseq_records.h"

/* Decode every block of `v` (parsed, so blocks cover the slices in order and
 * lie inside the data) into `out`: count × height × width × channels floats,
 * `out_floats` of them, caller allocates. On failure `message` (256 bytes)
 * names the block. */
pseq_result_t pseq_python_decode_volume(const pseq_volume_coded_t *v, float *out, size_t out_floats,
                                        char message[256]);

pseq_result_t pseq_python_decode_volume(const pseq_volume_coded_t *v, float *out, size_t out_floats,
                                        char message[256])
{
    const pseq_volume_t *g = &v->volume;
    size_t slice = (size_t)g->width * g->height * g->channels;
    if (v->codec != PSEQ_VOLUME_CODEC_WAVELET) {
        snprintf(message, 256, "volume codec %u is not one this library decodes", v->codec);
        return PSEQ_ERR_UNSUPPORTED;
    }
    if (slice == 0 || out_floats / slice != g->count || out_floats % slice) {
        snprintf(message, 256, "output of %zu floats for %u slices of %zu", out_floats, g->count, slice);
        return PSEQ_ERR_BUFFER_TOO_SMALL;
    }
    for (uint32_t b = 0; b < v->block_count; b++) {
        const pseq_volume_block_t *bl = &v->blocks[b];
        pseq_result_t rc = pseq_wavelet_decode(v->data + bl->offset, (size_t)bl->size, g->width, g->height,
                                               g->channels, bl->slice_count, out + (size_t)bl->first_slice * slice);
        if (rc) {
            snprintf(message, 256, "block %u (slices %u-%u): %s", b, bl->first_slice,
                     bl->first_slice + bl->slice_count - 1, pseq_strerror(rc));
            return rc;
        }
    }
    return PSEQ_OK;
}
