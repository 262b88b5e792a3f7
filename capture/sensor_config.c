/* sensor_config.c — the paper's sensor configuration, the DSLR-like set of
 * Fig. 5, and the rules every configuration obeys (spec/rig.md §2). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sensor_model.h"

static void common(pseq_sensor_config_t *c)
{
    memset(c, 0, sizeof *c);
    c->width = 512;
    c->height = 512;
    c->bits = 8;
    c->adc_row_s = 9.6e-6; /* §3.2: 9.6 µs per exposure and row */
    c->link_bps = 1e9;     /* §3.1: 1 Gb/s */
    c->link_word_bits = 16;
    c->black_level_dn = 6;
    c->saturation_dn = 250;
}

void pseq_sensor_paper(pseq_sensor_config_t *c)
{
    common(c);
    snprintf(c->name, sizeof c->name, "paper");
    /* §3.2–3.3: eight readouts, 2 µs to 37 ms, 1×/4× dual gain. The two
     * shortest share one 78 µs time slot (a pair of single readouts); the
     * other three integrations are each read at 1× and 4×. The times
     * between are chosen so consecutive readouts lie 2 to 2.6 f-stops apart
     * and one row's integrations fit head to tail in the frame
     * (spec/rig.md §2.1). */
    static const pseq_readout_t table[8] = {
        { 2e-6, 1 }, { 11e-6, 1 }, { 64e-6, 1 }, { 64e-6, 4 },
        { 1.5e-3, 1 }, { 1.5e-3, 4 }, { 37e-3, 1 }, { 37e-3, 4 },
    };
    c->readout_count = 8;
    memcpy(c->readouts, table, sizeof table);
    c->pair_count = 4;
    for (uint32_t p = 0; p < 4; p++) {
        c->pairs[p][0] = (uint8_t)(2 * p);
        c->pairs[p][1] = (uint8_t)(2 * p + 1);
    }
    /* "good pixel uniformity and low thermal noise ... our main source of
     * error is the 8 bit quantization" (§3.3). */
    c->noise.electrons_per_dn = 250; /* a full well of about 60 000 electrons at gain 1 */
    c->noise.read_dn = 0.35;
    c->noise.dark_offset_dn = 0.5;
    c->noise.dark_current_dn_s = 5;
    c->noise.prnu = 0.01;
}

void pseq_sensor_dslr(pseq_sensor_config_t *c)
{
    common(c);
    snprintf(c->name, sizeof c->name, "DSLR-like");
    /* Fig. 5's grey curve: "several more exposures taken only 2 f-stops
     * apart with 8 bit linear A/D conversion ... including very long
     * exposure times": 1/8000 s · 4^k, k = 0..9 (to 32.8 s). */
    c->readout_count = 10;
    double t = 125e-6;
    for (uint32_t j = 0; j < 10; j++, t *= 4) {
        c->readouts[j].time_s = t;
        c->readouts[j].gain = 1;
    }
    c->noise.electrons_per_dn = 250;
    c->noise.read_dn = 0.35;
}

pseq_result_t pseq_sensor_validate(const pseq_sensor_config_t *c, char message[512])
{
#define BAD(...)                                     \
    do {                                             \
        snprintf(message, 512, __VA_ARGS__);         \
        return PSEQ_ERR_INVALID_ARGUMENT;            \
    } while (0)
    if (c->width < 1 || c->width > 32768 || c->height < 1 || c->height > 32768)
        BAD("image size %ux%u: each side must be 1 to 32768", c->width, c->height);
    if (c->bits < 1 || c->bits > 16)
        BAD("bits %u: must be 1 to 16", c->bits);
    if (c->readout_count < 1 || c->readout_count > PSEQ_SENSOR_MAX_READOUTS)
        BAD("%u readouts: must be 1 to %d", c->readout_count, PSEQ_SENSOR_MAX_READOUTS);
    for (uint32_t j = 0; j < c->readout_count; j++) {
        const pseq_readout_t *r = &c->readouts[j];
        if (!(r->time_s > 0 && isfinite(r->time_s) && r->time_s <= 3600))
            BAD("readout %u: time %g s must be above 0 and at most 3600", j, r->time_s);
        if (!(r->gain > 0 && isfinite(r->gain) && r->gain <= 1e6))
            BAD("readout %u: gain %g must be above 0", j, r->gain);
        if (j > 0 && !(r->time_s * r->gain > c->readouts[j - 1].time_s * c->readouts[j - 1].gain))
            BAD("readout %u: time x gain must increase from readout to readout", j);
    }
    uint32_t used = 0;
    if (c->pair_count > PSEQ_SENSOR_MAX_PAIRS || 2 * c->pair_count > c->readout_count)
        BAD("%u pairs: at most %d and at most half the readouts", c->pair_count, PSEQ_SENSOR_MAX_PAIRS);
    for (uint32_t p = 0; p < c->pair_count; p++)
        for (int k = 0; k < 2; k++) {
            uint32_t j = c->pairs[p][k];
            if (j >= c->readout_count || (used >> j & 1))
                BAD("pair %u: readout %u does not exist or is in another pair", p, j);
            used |= 1u << j;
        }
    if (!(c->adc_row_s > 0 && isfinite(c->adc_row_s)))
        BAD("A/D time per row must be above 0");
    if (!(c->link_bps > 0 && isfinite(c->link_bps)))
        BAD("link bandwidth must be above 0");
    if (c->link_word_bits < 1 || c->link_word_bits > 64)
        BAD("link word of %u bits: must be 1 to 64", c->link_word_bits);
    double full = ldexp(1.0, (int)c->bits) - 1;
    if (!(c->black_level_dn >= 0 && c->black_level_dn < c->saturation_dn && c->saturation_dn <= full + 1))
        BAD("levels: need 0 <= black (%g) < saturation (%g) <= %g", c->black_level_dn, c->saturation_dn, full + 1);
    const pseq_sensor_noise_t *n = &c->noise;
    if (!(n->electrons_per_dn >= 0 && n->read_dn >= 0 && n->dark_offset_dn >= 0 && n->dark_current_dn_s >= 0 &&
          n->prnu >= 0 && n->prnu < 0.5) ||
        !isfinite(n->electrons_per_dn + n->read_dn + n->dark_offset_dn + n->dark_current_dn_s))
        BAD("noise: every figure must be finite and >= 0 (prnu below 0.5)");
    return PSEQ_OK;
#undef BAD
}
