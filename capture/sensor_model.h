/* sensor_model.h — the real-time light probe's HDR sensor (paper §3):
 * its configuration (exposure table, dual gain, on-sensor pairs, A/D and
 * link speeds, noise), its timing (Eq. 1 and the rolling schedule of §3.2),
 * its dynamic range and quantization error (§3.3, Fig. 5), and the
 * simulation of one pixel's readouts and the two-stage selection of the
 * best value (§3.2, §4.1). Truth and the defaults' derivation: spec/rig.md.
 *
 * Units: seconds, bits per second, DN (A/D counts). "Signal" is in DN per
 * second of integration at gain 1, i.e. radiance × sensitivity × flat field.
 * All functions are pure or write only to caller buffers; thread-safe.
 */
#ifndef PSEQ_SENSOR_MODEL_H
#define PSEQ_SENSOR_MODEL_H

#include <stdint.h>

#include "pseq.h"

#define PSEQ_SENSOR_MAX_READOUTS 16
#define PSEQ_SENSOR_MAX_PAIRS 8

/* One A/D readout: an integration time and the gain it is converted at.
 * Readouts with equal times are the dual-gain conversions of ONE integration
 * (they share its photo-electrons). */
typedef struct pseq_readout {
    double time_s;
    double gain;
} pseq_readout_t;

typedef struct pseq_sensor_noise {
    double electrons_per_dn;   /* conversion at gain 1: shot noise is Poisson in electrons; 0: none */
    double read_dn;            /* rms read noise of each A/D conversion, DN */
    double dark_offset_dn;     /* rms of the per-pixel dark offset (DSNU), DN at gain 1 */
    double dark_current_dn_s;  /* mean dark signal, DN per second at gain 1 (varies per pixel) */
    double prnu;               /* rms of the per-pixel gain (flat field), fraction */
} pseq_sensor_noise_t;

typedef struct pseq_sensor_config {
    char name[64];
    uint32_t width, height;    /* W, H */
    uint32_t bits;             /* A/D bits per readout (8) */
    uint32_t readout_count;    /* N */
    pseq_readout_t readouts[PSEQ_SENSOR_MAX_READOUTS]; /* strictly increasing time·gain */
    uint32_t pair_count;       /* on-sensor pairs (0: every readout is sent) */
    uint8_t pairs[PSEQ_SENSOR_MAX_PAIRS][2]; /* readout indices, each used once */
    double adc_row_s;          /* A/D time per row and readout (9.6 µs) */
    double link_bps;           /* camera link, bits per second (1 Gb/s) */
    uint32_t link_word_bits;   /* a pixel's bits per row are sent in whole words (16) */
    double black_level_dn;     /* constant offset of every readout */
    double saturation_dn;      /* readouts >= this are saturated */
    pseq_sensor_noise_t noise;
} pseq_sensor_config_t;

/* The paper's configuration (§3.2, §3.3; table and reasoning in spec/rig.md):
 * 8 readouts from 2 µs to 37 ms, 2 to 2.6 f-stops apart, 1×/4× dual gain,
 * four on-sensor pairs, 512×512, 8 bits, 9.6 µs/row, 1 Gb/s. */
void pseq_sensor_paper(pseq_sensor_config_t *c);
/* A DSLR-like set for Fig. 5's comparison: 8-bit linear, 10 exposures 2
 * f-stops apart from 1/8000 s to 32.8 s, no dual gain, no pairs. */
void pseq_sensor_dslr(pseq_sensor_config_t *c);
/* Check a configuration; on failure `message` (512) says what is wrong. */
pseq_result_t pseq_sensor_validate(const pseq_sensor_config_t *c, char message[512]);

/* ---- timing and bandwidth (Eq. 1; §3.2) ---- */
enum { PSEQ_BOUND_ADC = 0, PSEQ_BOUND_INTEGRATION = 1, PSEQ_BOUND_LINK = 2 };

typedef struct pseq_sensor_timing {
    /* Eq. 1 as printed: exposures processed one after another. */
    double t_c;                  /* T_c = H · adc_row */
    double t_p[PSEQ_SENSOR_MAX_READOUTS]; /* T_p,j = max(T_c, T_j) */
    double t_p_sum;
    double t_d;                  /* T_d = H·W·bits / link: one exposure over the link */
    double eq1_frame_s;          /* T_f = max(Σ T_p,j, N·T_d) */
    double eq1_fps;
    /* The rolling schedule (§3.2, Figs. 3–4): exposures of a row run head
     * to tail while other rows convert, so a frame needs the larger of the
     * column A/D converters' work, one row's integrations and the link. */
    double adc_s;                /* N · T_c */
    double integration_s;        /* Σ of the distinct integration times */
    double link_s;               /* H·W·bits_sent / link */
    double frame_s;
    double fps;
    int bound;                   /* PSEQ_BOUND_* */
    double row_time_s;           /* frame_s / H: one time slot; rows start this far apart */
    /* Bandwidth with the on-sensor pairwise selection (§3.2). */
    uint32_t selector_bits;      /* one per pair, per pixel and time slot */
    uint32_t raw_bits;           /* N·bits per pixel and frame without selection */
    uint32_t payload_bits;       /* (N − pairs)·bits + selector bits */
    uint32_t sent_bits;          /* payload padded to link words */
    double saving;               /* 1 − sent/raw */
    double eq1_link_s;           /* N·T_d: what the link would need without selection */
    double camera_bps;           /* sent bits · W · H · fps */
    uint32_t exponent_bits;      /* ⌈log2 N⌉ */
    double disk_bps;             /* mantissa + exponent per pixel · W · H · fps, one camera */
} pseq_sensor_timing_t;

void pseq_sensor_timing(const pseq_sensor_config_t *c, pseq_sensor_timing_t *t);

/* ---- dynamic range and quantization (§3.3, Fig. 5) ---- */
typedef struct pseq_sensor_range {
    double bits;          /* bits + log2(max(T·g)/min(T·g)): 8 + log2(4·37000/2) */
    double span_stops;    /* log2(max(T·g)/min(T·g)), the exposures' spread */
    double stops;         /* = bits: one f-stop is a factor 2 */
    double ratio;         /* (2^bits − 1) · max(T·g)/min(T·g) : 1 */
    double max_step_stops;/* largest gap between consecutive readouts */
    double min_step_stops;
} pseq_sensor_range_t;
void pseq_sensor_range(const pseq_sensor_config_t *c, pseq_sensor_range_t *r);

/* Relative quantization error at signal `signal` (DN/s at gain 1): half a
 * DN over the noise-free value of the readout the host selects (the highest
 * unsaturated one), capped at 1. Returns that readout, or -1 when every
 * readout saturates (then *rel_error is NaN). */
int pseq_sensor_quantization_error(const pseq_sensor_config_t *c, double signal, double *rel_error);

/* The signal range where the error stays <= `bound`: [*lo, *hi]; 0 if none.
 * (Scans a fine logarithmic grid; exact to 0.1%.) */
int pseq_sensor_range_within(const pseq_sensor_config_t *c, double bound, double *lo, double *hi);

/* ---- one pixel's readouts and the selection (§3.2, §4.1) ---- */

/* Fixed pattern of one camera from `seed`: dark[N][H][W] DN offsets
 * (gain_j·(offset + rate·T_j)) and flat[H][W] (mean 1). Caller allocates. */
void pseq_sensor_fixed_pattern(const pseq_sensor_config_t *c, uint64_t seed, uint32_t camera, float *dark,
                               float *flat);

/* All N readouts of a pixel whose signal (already times its flat field) is
 * `signal` DN/s at gain 1; dark[j] at dark[j·dark_stride]. With `noise`,
 * shot noise (per integration, shared by dual-gain readouts) and read noise
 * are drawn from the counter-based stream `key` (deterministic). Values are
 * rounded and clipped to [0, 2^bits − 1]. */
void pseq_sensor_expose(const pseq_sensor_config_t *c, double signal, const float *dark, size_t dark_stride,
                        int noise, uint64_t key, uint16_t *values);

/* The best of a set of readouts (`mask` bit j: readout j is available), by
 * §3.2's "sequential conditional update" up the exposures: the longest
 * exposure whose value is below saturation (without noise: the highest
 * unsaturated value); if all saturate, the shortest. Returns its index. */
int pseq_sensor_pick(const pseq_sensor_config_t *c, const uint16_t *values, uint32_t mask);

/* The on-sensor stage: for each pair the better value (pseq_sensor_pick of
 * the two; `selectors` may be NULL); *selectors gets bit p = 1 when pair p sent its second readout.
 * Returns the mask of readouts sent to the host (unpaired ones always). */
uint32_t pseq_sensor_pair_select(const pseq_sensor_config_t *c, const uint16_t *values, uint32_t *selectors);

/* Both stages: the exponent (readout index) and mantissa the host stores. */
void pseq_sensor_select(const pseq_sensor_config_t *c, const uint16_t *values, uint8_t *mantissa,
                        uint8_t *exponent);

/* Eq. 3's factor for readout j of a camera with `sensitivity` (DN per
 * radiance unit per second at gain 1): k_j = 1/(sensitivity · T_j · gain_j). */
double pseq_sensor_k(const pseq_sensor_config_t *c, double sensitivity, uint32_t j);

#endif /* PSEQ_SENSOR_MODEL_H */
