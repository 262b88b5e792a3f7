/* sensor_timing.c — frame time, bandwidth, dynamic range and quantization
 * error of a sensor configuration (paper Eq. 1, §3.2, §3.3, Fig. 5;
 * spec/rig.md §3–4). */
#include <math.h>
#include <string.h>

#include "sensor_model.h"

/* Dual-gain readouts share their integration: count each time once. */
static double distinct_integration_s(const pseq_sensor_config_t *c)
{
    double sum = 0;
    for (uint32_t j = 0; j < c->readout_count; j++) {
        int seen = 0;
        for (uint32_t i = 0; i < j; i++)
            if (c->readouts[i].time_s == c->readouts[j].time_s)
                seen = 1;
        if (!seen)
            sum += c->readouts[j].time_s;
    }
    return sum;
}

void pseq_sensor_timing(const pseq_sensor_config_t *c, pseq_sensor_timing_t *t)
{
    memset(t, 0, sizeof *t);
    const double h = c->height, w = c->width, n = c->readout_count;
    /* Eq. 1 */
    t->t_c = h * c->adc_row_s;
    for (uint32_t j = 0; j < c->readout_count; j++) {
        t->t_p[j] = fmax(t->t_c, c->readouts[j].time_s);
        t->t_p_sum += t->t_p[j];
    }
    t->t_d = h * w * c->bits / c->link_bps;
    t->eq1_link_s = n * t->t_d;
    t->eq1_frame_s = fmax(t->t_p_sum, t->eq1_link_s);
    t->eq1_fps = 1.0 / t->eq1_frame_s;

    /* §3.2: per pixel and time slot, each pair sends one value plus one
     * selector bit; the paper's 4 × 8 + 4 = 36 bits go as three 16-bit
     * words, "48 bit ... for each row of eight 8 bit exposures". */
    t->selector_bits = c->pair_count;
    t->raw_bits = c->readout_count * c->bits;
    t->payload_bits = (c->readout_count - c->pair_count) * c->bits + c->pair_count;
    t->sent_bits = (t->payload_bits + c->link_word_bits - 1) / c->link_word_bits * c->link_word_bits;
    t->saving = 1.0 - (double)t->sent_bits / t->raw_bits;

    /* The rolling schedule: every row needs N conversions of adc_row_s on
     * its column converters (N·T_c per frame), its integrations head to
     * tail, and its bits over the link. */
    t->adc_s = n * t->t_c;
    t->integration_s = distinct_integration_s(c);
    t->link_s = h * w * t->sent_bits / c->link_bps;
    t->frame_s = t->adc_s;
    t->bound = PSEQ_BOUND_ADC;
    if (t->integration_s > t->frame_s) {
        t->frame_s = t->integration_s;
        t->bound = PSEQ_BOUND_INTEGRATION;
    }
    if (t->link_s > t->frame_s) {
        t->frame_s = t->link_s;
        t->bound = PSEQ_BOUND_LINK;
    }
    t->fps = 1.0 / t->frame_s;
    t->row_time_s = t->frame_s / h;
    t->camera_bps = t->sent_bits * w * h * t->fps;
    /* As stored: 8-bit mantissas and the container's packed 4-bit exponent
     * plane (8-bit beyond 16 exposures), spec/format.md §6.4. */
    t->exponent_bits = c->readout_count <= 16 ? 4 : 8;
    t->disk_bps = (c->bits + t->exponent_bits) * w * h * t->fps;
}

static double exposure(const pseq_sensor_config_t *c, uint32_t j)
{
    return c->readouts[j].time_s * c->readouts[j].gain;
}

void pseq_sensor_range(const pseq_sensor_config_t *c, pseq_sensor_range_t *r)
{
    memset(r, 0, sizeof *r);
    double lo = exposure(c, 0), hi = exposure(c, c->readout_count - 1);
    r->span_stops = log2(hi / lo);
    r->bits = c->bits + r->span_stops; /* §3.3: 8 + log2(4·37000/2) */
    r->stops = r->bits;
    r->ratio = (ldexp(1.0, (int)c->bits) - 1) * hi / lo;
    r->min_step_stops = c->readout_count > 1 ? INFINITY : 0;
    for (uint32_t j = 1; j < c->readout_count; j++) {
        double s = log2(exposure(c, j) / exposure(c, j - 1));
        r->min_step_stops = fmin(r->min_step_stops, s);
        r->max_step_stops = fmax(r->max_step_stops, s);
    }
}

int pseq_sensor_quantization_error(const pseq_sensor_config_t *c, double signal, double *rel_error)
{
    /* The host keeps the highest unsaturated value (§3.2), i.e. the longest
     * exposure whose value stays below saturation. */
    for (int j = (int)c->readout_count - 1; j >= 0; j--) {
        double x = signal * exposure(c, (uint32_t)j);
        if (x + c->black_level_dn < c->saturation_dn) {
            *rel_error = x > 0.5 ? 0.5 / x : 1.0;
            return j;
        }
    }
    *rel_error = NAN;
    return -1;
}

int pseq_sensor_range_within(const pseq_sensor_config_t *c, double bound, double *lo, double *hi)
{
    /* From where the longest exposure reads 0.1 DN to where the shortest
     * saturates, in 0.1% steps; keep the longest run within the bound. */
    double start = 0.1 / exposure(c, c->readout_count - 1);
    double stop = 2 * c->saturation_dn / exposure(c, 0);
    const double step = 1.001;
    double run_lo = 0, best_lo = 0, best_hi = 0, prev = 0;
    int in_run = 0, found = 0;
    for (double s = start; s <= stop; s *= step) {
        double e;
        int ok = pseq_sensor_quantization_error(c, s, &e) >= 0 && e <= bound;
        if (ok && !in_run) {
            run_lo = s;
            in_run = 1;
        }
        if (!ok && in_run) {
            in_run = 0;
            if (!found || prev / run_lo > best_hi / best_lo) {
                best_lo = run_lo;
                best_hi = prev;
                found = 1;
            }
        }
        prev = s;
    }
    if (in_run && (!found || prev / run_lo > best_hi / best_lo)) {
        best_lo = run_lo;
        best_hi = prev;
        found = 1;
    }
    *lo = best_lo;
    *hi = best_hi;
    return found;
}
