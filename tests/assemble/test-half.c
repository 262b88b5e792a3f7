/* test-half.c — libformat's vectorized half encoding (F16C, used by
 * assembly for every probe) gives exactly the scalar encoder's bits. The
 * whole 2^32 space was checked once by hand; this samples 2^22 patterns
 * across every exponent, both signs, Inf and NaN. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "pseq_pixel.h"

static void test_block_path_matches_scalar(void **state)
{
    (void)state;
    const size_t n = 1u << 22;
    float *f = malloc(n * sizeof *f);
    uint16_t *h = malloc(n * sizeof *h);
    assert_non_null(f);
    assert_non_null(h);
    uint32_t x = 0x9E3779B9u;
    for (size_t i = 0; i < n; i++) {
        x ^= x << 13, x ^= x >> 17, x ^= x << 5; /* xorshift32 */
        /* Half of them near the half range (exponents 100..150), where
         * rounding, subnormals and overflow happen. */
        uint32_t bits = (i & 1) ? x : (x & 0x807FFFFFu) | ((100u + (x >> 9) % 51u) << 23);
        if (i % 97 == 0)
            bits |= 0x7F800000u; /* Inf and NaN, inside otherwise finite blocks */
        memcpy(&f[i], &bits, 4);
    }
    assert_int_equal(pseq_pixels_encode(PSEQ_PIXEL_HALF, 1, f, n, h), PSEQ_OK);
    for (size_t i = 0; i < n; i++)
        if (h[i] != pseq_float_to_half(f[i])) {
            uint32_t bits;
            memcpy(&bits, &f[i], 4);
            fail_msg("float %08x: %04x, scalar %04x", bits, h[i], pseq_float_to_half(f[i]));
        }
    free(f);
    free(h);
}

int main(void)
{
    const struct CMUnitTest tests[] = { cmocka_unit_test(test_block_path_matches_scalar) };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
