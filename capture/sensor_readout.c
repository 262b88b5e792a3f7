/* sensor_readout.c — one pixel's readouts with noise, and the two-stage
 * selection of its best value (paper §3.2, §4.1; spec/rig.md §5). */
#include <math.h>

#include "libformat/util/rng.h"
#include "sensor_model.h"

/* Stream tags, so the fixed pattern and each frame's noise never share draws. */
#define TAG_FIXED_PATTERN 0x465058ull /* "FPX" */

void pseq_sensor_fixed_pattern(const pseq_sensor_config_t *c, uint64_t seed, uint32_t camera, float *dark,
                               float *flat)
{
    const size_t plane = (size_t)c->width * c->height;
    double flat_sum = 0;
    for (size_t i = 0; i < plane; i++) {
        rng_t r = rng_stream(rng_key(seed, TAG_FIXED_PATTERN, camera, i));
        double offset = c->noise.dark_offset_dn * rng_normal(&r);
        double rate = c->noise.dark_current_dn_s * fmax(0.0, 1.0 + 0.5 * rng_normal(&r));
        double f = 1.0 + c->noise.prnu * rng_normal(&r);
        f = fmin(1.5, fmax(0.5, f));
        flat[i] = (float)f;
        flat_sum += f;
        /* Dark signal integrates with time and is amplified like light. */
        for (uint32_t j = 0; j < c->readout_count; j++)
            dark[j * plane + i] = (float)(c->readouts[j].gain * (offset + rate * c->readouts[j].time_s));
    }
    /* Mean exactly 1, so the flat field only redistributes. */
    float scale = (float)(plane / flat_sum);
    for (size_t i = 0; i < plane; i++)
        flat[i] *= scale;
}

void pseq_sensor_expose(const pseq_sensor_config_t *c, double signal, const float *dark, size_t dark_stride,
                        int noise, uint64_t key, uint16_t *values)
{
    rng_t r = rng_stream(key);
    const double full = ldexp(1.0, (int)c->bits) - 1;
    const double epd = c->noise.electrons_per_dn;
    double charge[PSEQ_SENSOR_MAX_READOUTS]; /* DN at gain 1 of each readout's integration */
    int drawn[PSEQ_SENSOR_MAX_READOUTS];
    signal = signal > 0 ? signal : 0;
    for (uint32_t j = 0; j < c->readout_count; j++) {
        const pseq_readout_t *ro = &c->readouts[j];
        const double mean = signal * ro->time_s;
        const double base = dark[j * dark_stride] + c->black_level_dn;
        /* A readout that clips for certain (8 sigma above full scale) needs
         * no draws: it reads full scale whatever the noise. */
        if (noise) {
            double sigma = ro->gain * (epd > 0 ? sqrt(mean / epd) : 0) + c->noise.read_dn;
            if (ro->gain * mean + base - 8 * sigma > full + 0.5) {
                values[j] = (uint16_t)full;
                drawn[j] = 0;
                continue;
            }
        }
        int shared = -1;
        for (uint32_t i = 0; i < j; i++)
            if (c->readouts[i].time_s == ro->time_s && drawn[i])
                shared = (int)i;
        if (shared >= 0) {
            charge[j] = charge[shared]; /* dual gain: the same electrons, converted again */
        } else if (noise && epd > 0) {
            charge[j] = rng_poisson(&r, mean * epd) / epd;
        } else {
            charge[j] = mean;
        }
        drawn[j] = 1;
        double v = ro->gain * charge[j] + base;
        if (noise)
            v += c->noise.read_dn * rng_normal(&r);
        v = floor(v + 0.5);
        values[j] = (uint16_t)(v < 0 ? 0 : v > full ? full : v);
    }
}

int pseq_sensor_pick(const pseq_sensor_config_t *c, const uint16_t *values, uint32_t mask)
{
    /* §3.2: "a comparison against a saturation threshold and a sequential
     * conditional update of a single value over the set of exposures": going
     * up in exposure, every unsaturated value replaces the kept one, so the
     * longest unsaturated exposure wins. Without noise that is the highest
     * unsaturated value; with noise it never trades a dark pixel's long
     * exposure for a short one that happens to read a DN more. */
    int shortest = -1, kept = -1;
    for (uint32_t j = 0; j < c->readout_count; j++) {
        if (!(mask >> j & 1))
            continue;
        if (shortest < 0)
            shortest = (int)j;
        if (values[j] < c->saturation_dn)
            kept = (int)j;
    }
    return kept >= 0 ? kept : shortest; /* all saturated: the shortest, flagged by its value */
}

uint32_t pseq_sensor_pair_select(const pseq_sensor_config_t *c, const uint16_t *values, uint32_t *selectors)
{
    uint32_t mask = (c->readout_count >= 32 ? ~0u : (1u << c->readout_count) - 1), sel = 0;
    for (uint32_t p = 0; p < c->pair_count; p++) {
        uint32_t a = c->pairs[p][0], b = c->pairs[p][1];
        int w = pseq_sensor_pick(c, values, (1u << a) | (1u << b));
        mask &= ~(1u << (w == (int)a ? b : a));
        if (w == (int)b)
            sel |= 1u << p;
    }
    if (selectors)
        *selectors = sel;
    return mask;
}

void pseq_sensor_select(const pseq_sensor_config_t *c, const uint16_t *values, uint8_t *mantissa, uint8_t *exponent)
{
    uint32_t sent = pseq_sensor_pair_select(c, values, NULL);
    int j = pseq_sensor_pick(c, values, sent);
    *exponent = (uint8_t)j;
    *mantissa = (uint8_t)(values[j] > 255 ? 255 : values[j]);
}

double pseq_sensor_k(const pseq_sensor_config_t *c, double sensitivity, uint32_t j)
{
    return 1.0 / (sensitivity * c->readouts[j].time_s * c->readouts[j].gain);
}
