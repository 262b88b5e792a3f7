/* fuzz-wavelet.c — the wavelet block decoder (libformat/wavelet_codec.c,
 * spec/format.md §6.10.1) on arbitrary bytes: the block's own header
 * names its size (capped here), and decoding must return a code without
 * crashing or reading outside the bytes, and a block that decodes must
 * still refuse a size other than its header's. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_codec.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static uint32_t rd32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 56)
        return 0;
    uint32_t c = rd32(data + 24), s = rd32(data + 28), w = rd32(data + 32), h = rd32(data + 36);
    if (c == 0 || c > 4 || s == 0 || w == 0 || h == 0 || s > 64 || w > 256 || h > 256 ||
        (uint64_t)w * h * s * c > 1 << 16)
        return 0;
    size_t n = (size_t)w * h * s * c;
    float *out = malloc(n * sizeof(float));
    if (!out)
        return 0;
    if (pseq_wavelet_decode(data, size, w, h, c, s, out) == PSEQ_OK) {
        /* A decodable block must also refuse another size. */
        if (pseq_wavelet_decode(data, size, w + 1, h, c, s, out) == PSEQ_OK)
            abort();
    }
    free(out);
    return 0;
}
