/* cmd_plan.c — `pseq plan`: what a sensor configuration achieves: the
 * paper's Eq. 1 and the rolling schedule's frame time, the on-sensor
 * selection's bandwidth, the dynamic range, and Fig. 5 (relative
 * quantization error against irradiance) as PNG and SVG. Model:
 * capture/sensor_model.h, spec/rig.md. */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "capture/fig5.h"
#include "capture/rig.h"

static const char usage[] =
    "usage: pseq plan [OPTIONS]\n"
    "\n"
    "Print what a light probe sensor configuration achieves (Unger et al. 2007,\n"
    "sections 3.2-3.3): the frame time by Eq. 1 and by the rolling schedule, the\n"
    "frame rate, the bandwidth with the on-sensor pairwise selection, the dynamic\n"
    "range in bits and f-stops, and the relative quantization error (Fig. 5)\n"
    "against a DSLR-like exposure set. The paper's configuration is the default.\n"
    "\n"
    "  --rig FILE              rig file (JSON, spec/rig.md): sensor and comparison set\n"
    "  --size WxH              image size (512x512)\n"
    "  --readouts LIST         exposure times in microseconds, comma-separated,\n"
    "                          increasing in time x gain (2,11,64,64,1500,1500,37000,37000)\n"
    "  --gains LIST            the readouts' gains (1,1,1,4,1,4,1,4); default all 1\n"
    "                          when --readouts is given\n"
    "  --pairs LIST|none       on-sensor pairs as A-B readout indices (0-1,2-3,4-5,6-7);\n"
    "                          default none when --readouts is given\n"
    "  --bits N                A/D bits (8); black and saturation levels scale along\n"
    "  --adc-us X              A/D time per row and readout, microseconds (9.6)\n"
    "  --link-gbps X           camera link bandwidth, Gb/s (1)\n"
    "  --compare-readouts LIST the comparison set's times (10 times 125 us x 4^k)\n"
    "  --compare-gains LIST    its gains (all 1)\n"
    "  --fps F                 also give data rates at this frame rate (at most the maximum)\n"
    "  --cameras N             cameras for the totals (the rig's, 3)\n"
    "  --plot PREFIX           draw Fig. 5 as PREFIX.png and PREFIX.svg\n"
    "  --json                  print the figures as JSON instead\n";

/* "2,11,64" → values; returns the count or -1 after an error naming `what`. */
static int parse_list(const char *text, const char *what, double min, double max, double *out, int cap)
{
    int n = 0;
    const char *p = text;
    while (*p) {
        char *end = NULL;
        errno = 0;
        double v = strtod(p, &end);
        if (end == p || errno || !isfinite(v) || v < min || v > max || (*end && *end != ',') || n == cap) {
            cli_error("%s: '%s' is not a list of at most %d numbers from %g to %g", what, text, cap, min, max);
            return -1;
        }
        out[n++] = v;
        p = *end ? end + 1 : end;
        if (*end == ',' && !*p) {
            cli_error("%s: '%s' ends with a comma", what, text);
            return -1;
        }
    }
    if (n == 0)
        cli_error("%s: empty list", what);
    return n ? n : -1;
}

static int parse_pairs(const char *text, pseq_sensor_config_t *s)
{
    if (strcmp(text, "none") == 0) {
        s->pair_count = 0;
        return 0;
    }
    uint32_t n = 0;
    const char *p = text;
    while (*p) {
        unsigned a, b;
        int used = 0;
        if (n == PSEQ_SENSOR_MAX_PAIRS || sscanf(p, "%u-%u%n", &a, &b, &used) != 2 || a > 255 || b > 255 ||
            (p[used] && p[used] != ',')) {
            cli_error("--pairs: '%s' is not 'none' or a list like 0-1,2-3 (at most %d pairs)", text,
                      PSEQ_SENSOR_MAX_PAIRS);
            return -1;
        }
        s->pairs[n][0] = (uint8_t)a;
        s->pairs[n][1] = (uint8_t)b;
        n++;
        p += used + (p[used] == ',');
    }
    s->pair_count = n;
    return 0;
}

static void fmt_time(double s, char *buf, size_t size)
{
    if (s < 1e-3)
        snprintf(buf, size, "%.4g us", s * 1e6);
    else if (s < 1)
        snprintf(buf, size, "%.5g ms", s * 1e3);
    else
        snprintf(buf, size, "%.5g s", s);
}

static const char *bound_name(int b)
{
    return b == PSEQ_BOUND_ADC ? "the A/D converters" : b == PSEQ_BOUND_INTEGRATION ? "the integration times" : "the link";
}

static int pair_of(const pseq_sensor_config_t *c, uint32_t j, char *buf, size_t size)
{
    for (uint32_t p = 0; p < c->pair_count; p++)
        for (int k = 0; k < 2; k++)
            if (c->pairs[p][k] == j) {
                snprintf(buf, size, "%u%c", p, k ? 'b' : 'a');
                return 1;
            }
    snprintf(buf, size, "-");
    return 0;
}

static void print_error_range(const pseq_sensor_config_t *c)
{
    static const double bounds[] = { 0.01, 0.02, 0.05 };
    printf("  %s:\n", c->name);
    for (size_t i = 0; i < sizeof bounds / sizeof *bounds; i++) {
        double lo, hi;
        if (pseq_sensor_range_within(c, bounds[i], &lo, &hi))
            printf("    <= %2.0f%%  from E = %-10.4g to %-10.4g  (%.2f decades, %.1f f-stops)\n", bounds[i] * 100, lo,
                   hi, log10(hi / lo), log2(hi / lo));
        else
            printf("    <= %2.0f%%  nowhere\n", bounds[i] * 100);
    }
}

static void print_text(const pseq_rig_t *rig, const pseq_sensor_timing_t *t, const pseq_sensor_range_t *r,
                       double fps, uint32_t cameras)
{
    const pseq_sensor_config_t *c = &rig->sensor;
    char a[32], b[32], d[32];
    printf("Sensor configuration '%s' (rig '%s')\n", c->name, rig->name);
    printf("  %u x %u pixels, %u-bit A/D, %.4g us per row and readout, link %.4g Gb/s in %u-bit words\n", c->width,
           c->height, c->bits, c->adc_row_s * 1e6, c->link_bps * 1e-9, c->link_word_bits);
    printf("  black level %g DN, saturation at %g DN\n", c->black_level_dn, c->saturation_dn);
    printf("\nReadouts (N = %u), in exposure-table order:\n", c->readout_count);
    printf("   j  T_j          gain  T_j*gain     f-stops up  pair  T_p,j\n");
    for (uint32_t j = 0; j < c->readout_count; j++) {
        fmt_time(c->readouts[j].time_s, a, sizeof a);
        fmt_time(c->readouts[j].time_s * c->readouts[j].gain, b, sizeof b);
        fmt_time(t->t_p[j], d, sizeof d);
        char pr[8], step[16] = "-";
        pair_of(c, j, pr, sizeof pr);
        if (j)
            snprintf(step, sizeof step, "%+.2f",
                     log2(c->readouts[j].time_s * c->readouts[j].gain /
                          (c->readouts[j - 1].time_s * c->readouts[j - 1].gain)));
        printf("  %2u  %-11s  %-4g  %-11s  %-10s  %-4s  %s\n", j, a, c->readouts[j].gain, b, step, pr, d);
    }
    printf("\nEq. 1, as printed (each readout processed in full, one after another):\n");
    fmt_time(t->t_c, a, sizeof a);
    printf("  T_c = H * %.4g us                 = %s\n", c->adc_row_s * 1e6, a);
    fmt_time(t->t_p_sum, a, sizeof a);
    printf("  sum_j T_p,j = sum_j max(T_c, T_j)  = %s\n", a);
    fmt_time(t->t_d, a, sizeof a);
    fmt_time(t->eq1_link_s, b, sizeof b);
    printf("  T_d = H * W * %u bit / link         = %s;  N * T_d = %s\n", c->bits, a, b);
    fmt_time(t->eq1_frame_s, a, sizeof a);
    printf("  T_f = max(sum T_p,j, N * T_d)      = %s  ->  %.2f frames per second\n", a, t->eq1_fps);
    printf("\nRolling schedule (section 3.2: a row's exposures head to tail, rows in a moving window):\n");
    fmt_time(t->adc_s, a, sizeof a);
    printf("  A/D:          N * T_c                     = %s\n", a);
    fmt_time(t->integration_s, a, sizeof a);
    printf("  integration:  sum of the distinct T_j     = %s\n", a);
    fmt_time(t->link_s, a, sizeof a);
    printf("  link:         H * W * %u bit / link       = %s\n", t->sent_bits, a);
    fmt_time(t->frame_s, a, sizeof a);
    fmt_time(t->row_time_s, b, sizeof b);
    printf("  T_f = %s, bound by %s  ->  %.2f frames per second; rows start %s apart\n", a, bound_name(t->bound),
           t->fps, b);
    printf("\nOn-sensor pairwise selection (section 3.2):\n");
    if (c->pair_count)
        printf("  %u pairs: each sends its better value and a selector bit, per pixel and time slot:\n"
               "  %u x %u + %u = %u bits, sent as %u-bit words: %u bits per pixel instead of %u, saving %.1f%%\n",
               c->pair_count, c->readout_count - c->pair_count, c->bits, t->selector_bits, t->payload_bits,
               c->link_word_bits, t->sent_bits, t->raw_bits, 100 * t->saving);
    else
        printf("  none: %u readouts x %u bits = %u bits per pixel\n", c->readout_count, c->bits, t->raw_bits);
    double rates[2] = { t->fps, fps };
    for (int i = 0; i < (fps > 0 ? 2 : 1); i++)
        printf("  at %.2f fps: link %.4f Gb/s per camera, %.3f Gb/s for %u; to disk (%u-bit mantissa + %u-bit\n"
               "    exponent) %.1f Mb/s per camera, %.1f Mb/s for %u\n",
               rates[i], t->camera_bps * rates[i] / t->fps * 1e-9, cameras * t->camera_bps * rates[i] / t->fps * 1e-9,
               cameras, c->bits, t->exponent_bits, t->disk_bps * rates[i] / t->fps * 1e-6,
               cameras * t->disk_bps * rates[i] / t->fps * 1e-6, cameras);
    printf("\nDynamic range (section 3.3):\n");
    fmt_time(c->readouts[c->readout_count - 1].time_s * c->readouts[c->readout_count - 1].gain, a, sizeof a);
    fmt_time(c->readouts[0].time_s * c->readouts[0].gain, b, sizeof b);
    printf("  %u + log2(%s / %s) = %.2f bits = %.2f f-stops, %.3g : 1\n", c->bits, a, b, r->bits, r->stops, r->ratio);
    printf("  the readouts span %.2f f-stops, %.2f to %.2f f-stops apart\n", r->span_stops, r->min_step_stops,
           r->max_step_stops);
    printf("\nRelative quantization error (Fig. 5), half a DN over the value kept:\n");
    print_error_range(c);
    print_error_range(&rig->compare);
}

static int print_json(const pseq_rig_t *rig, const pseq_sensor_timing_t *t, const pseq_sensor_range_t *r)
{
    const pseq_sensor_config_t *c = &rig->sensor;
    json_t *ro = json_array();
    for (uint32_t j = 0; j < c->readout_count; j++)
        json_array_append_new(ro, json_pack("{s:f, s:f, s:f}", "time_s", c->readouts[j].time_s, "gain",
                                            c->readouts[j].gain, "t_p_s", t->t_p[j]));
    json_t *eq1 = json_pack("{s:f, s:f, s:f, s:f, s:f, s:f}", "t_c_s", t->t_c, "t_p_sum_s", t->t_p_sum, "t_d_s",
                            t->t_d, "n_t_d_s", t->eq1_link_s, "t_f_s", t->eq1_frame_s, "fps", t->eq1_fps);
    json_t *roll = json_pack("{s:f, s:f, s:f, s:f, s:f, s:f, s:s}", "adc_s", t->adc_s, "integration_s",
                             t->integration_s, "link_s", t->link_s, "t_f_s", t->frame_s, "fps", t->fps,
                             "row_time_s", t->row_time_s, "bound",
                             t->bound == PSEQ_BOUND_ADC ? "adc" : t->bound == PSEQ_BOUND_INTEGRATION ? "integration"
                                                                                                    : "link");
    json_t *bw = json_pack("{s:i, s:i, s:i, s:i, s:f, s:f, s:f}", "pairs", (int)c->pair_count, "raw_bits",
                           (int)t->raw_bits, "payload_bits", (int)t->payload_bits, "sent_bits", (int)t->sent_bits,
                           "saving", t->saving, "camera_bps", t->camera_bps, "disk_bps", t->disk_bps);
    json_t *dr = json_pack("{s:f, s:f, s:f, s:f}", "bits", r->bits, "stops", r->stops, "span_stops", r->span_stops,
                           "ratio", r->ratio);
    json_t *q = json_object();
    const pseq_sensor_config_t *sets[2] = { c, &rig->compare };
    for (int i = 0; i < 2; i++) {
        double lo, hi;
        json_t *o = json_object();
        if (pseq_sensor_range_within(sets[i], 0.01, &lo, &hi))
            json_object_set_new(o, "within_1pc", json_pack("[f, f]", lo, hi));
        if (pseq_sensor_range_within(sets[i], 0.05, &lo, &hi))
            json_object_set_new(o, "within_5pc", json_pack("[f, f]", lo, hi));
        json_object_set_new(q, sets[i]->name, o);
    }
    json_t *root = json_pack("{s:s, s:i, s:i, s:i, s:o, s:o, s:o, s:o, s:o, s:o}", "name", c->name, "width",
                             (int)c->width, "height", (int)c->height, "bits", (int)c->bits, "readouts", ro, "eq1", eq1,
                             "rolling", roll, "bandwidth", bw, "dynamic_range", dr, "quantization", q);
    if (!root)
        return cli_error("cannot build the JSON output"), CLI_FAILED;
    char *s = json_dumps(root, JSON_INDENT(2) | JSON_REAL_PRECISION(10));
    json_decref(root);
    if (!s)
        return cli_error("out of memory"), CLI_FAILED;
    puts(s);
    free(s);
    return CLI_OK;
}

int cmd_plan(int argc, char **argv)
{
    const char *rig_path = NULL, *plot = NULL, *size = NULL, *readouts = NULL, *gains = NULL, *pairs = NULL;
    const char *cmp_readouts = NULL, *cmp_gains = NULL;
    double adc_us = 0, link_gbps = 0, fps = 0;
    long long bits = 0, cameras = 0;
    int json = 0;
    enum {
        OPT_JSON = CLI_OPT_COMMAND, OPT_RIG, OPT_PLOT, OPT_SIZE, OPT_READOUTS, OPT_GAINS, OPT_PAIRS,
        OPT_COMPARE_READOUTS, OPT_COMPARE_GAINS, OPT_ADC_US, OPT_LINK_GBPS, OPT_FPS, OPT_BITS, OPT_CAMERAS
    };
    static const struct option options[] = {
        CLI_OPTION_HELP,
        { "json", no_argument, NULL, OPT_JSON },
        { "rig", required_argument, NULL, OPT_RIG },
        { "plot", required_argument, NULL, OPT_PLOT },
        { "size", required_argument, NULL, OPT_SIZE },
        { "readouts", required_argument, NULL, OPT_READOUTS },
        { "gains", required_argument, NULL, OPT_GAINS },
        { "pairs", required_argument, NULL, OPT_PAIRS },
        { "compare-readouts", required_argument, NULL, OPT_COMPARE_READOUTS },
        { "compare-gains", required_argument, NULL, OPT_COMPARE_GAINS },
        { "adc-us", required_argument, NULL, OPT_ADC_US },
        { "link-gbps", required_argument, NULL, OPT_LINK_GBPS },
        { "fps", required_argument, NULL, OPT_FPS },
        { "bits", required_argument, NULL, OPT_BITS },
        { "cameras", required_argument, NULL, OPT_CAMERAS },
        CLI_OPTIONS_END
    };
    cli_options_t args = CLI_OPTIONS(argc, argv, options);
    int opt;
    while ((opt = cli_next_option(&args)) != -1) {
        const char *v = args.value, *o = args.name;
        int bad = 0;
        switch (opt) {
        case 'h':
            fputs(usage, stdout);
            return CLI_OK;
        case OPT_JSON: json = 1; break;
        case OPT_RIG: rig_path = v; break;
        case OPT_PLOT: plot = v; break;
        case OPT_SIZE: size = v; break;
        case OPT_READOUTS: readouts = v; break;
        case OPT_GAINS: gains = v; break;
        case OPT_PAIRS: pairs = v; break;
        case OPT_COMPARE_READOUTS: cmp_readouts = v; break;
        case OPT_COMPARE_GAINS: cmp_gains = v; break;
        case OPT_ADC_US: bad = cli_parse_double(v, o, 1e-6, 1e6, &adc_us); break;
        case OPT_LINK_GBPS: bad = cli_parse_double(v, o, 1e-9, 1e6, &link_gbps); break;
        case OPT_FPS: bad = cli_parse_double(v, o, 1e-6, 1e9, &fps); break;
        case OPT_BITS: bad = cli_parse_int(v, o, 1, 16, &bits); break;
        case OPT_CAMERAS: bad = cli_parse_int(v, o, 1, PSEQ_RIG_MAX_CAMERAS, &cameras); break;
        case CLI_ARGUMENT: return cli_usage_error("unexpected '%s'", v);
        default: /* cli_next_option's usage error */
            bad = 1;
        }
        if (bad)
            return CLI_USAGE;
    }

    pseq_rig_t rig;
    char msg[512];
    if (rig_path) {
        if (pseq_rig_load(rig_path, &rig, msg)) {
            cli_error("%s", msg);
            return CLI_FAILED;
        }
    } else {
        pseq_rig_paper(&rig);
    }
    pseq_sensor_config_t *c = &rig.sensor;
    if (size) {
        uint32_t w, h;
        if (cli_parse_size(size, "--size", 1, 32768, &w, &h))
            return CLI_USAGE;
        pseq_rig_set_size(&rig, w, h);
    }
    double list[PSEQ_SENSOR_MAX_READOUTS];
    const struct {
        const char *times, *gains, *what;
        pseq_sensor_config_t *set;
    } sets[2] = { { readouts, gains, "--readouts", c }, { cmp_readouts, cmp_gains, "--compare-readouts", &rig.compare } };
    for (int s = 0; s < 2; s++) {
        pseq_sensor_config_t *set = sets[s].set;
        if (sets[s].times) {
            int n = parse_list(sets[s].times, sets[s].what, 1e-6, 3.6e9, list, PSEQ_SENSOR_MAX_READOUTS);
            if (n < 0)
                return CLI_USAGE;
            set->readout_count = (uint32_t)n;
            snprintf(set->name, sizeof set->name, "%s", s ? "comparison" : "custom");
            for (int j = 0; j < n; j++) {
                set->readouts[j].time_s = list[j] * 1e-6;
                set->readouts[j].gain = 1;
            }
            set->pair_count = 0;
        }
        if (sets[s].gains) {
            const char *what = s ? "--compare-gains" : "--gains";
            int n = parse_list(sets[s].gains, what, 1e-6, 1e6, list, PSEQ_SENSOR_MAX_READOUTS);
            if (n < 0)
                return CLI_USAGE;
            if ((uint32_t)n != set->readout_count)
                return cli_usage_error("%s: %d gains for %u readouts", what, n, set->readout_count);
            for (int j = 0; j < n; j++)
                set->readouts[j].gain = list[j];
        }
    }
    if (pairs && parse_pairs(pairs, c))
        return CLI_USAGE;
    if (bits) { /* the black and saturation levels keep their place in the range */
        double f = ldexp(1.0, (int)bits - (int)c->bits);
        c->black_level_dn *= f;
        c->saturation_dn *= f;
        c->bits = (uint32_t)bits;
    }
    if (adc_us > 0)
        c->adc_row_s = adc_us * 1e-6;
    if (link_gbps > 0)
        c->link_bps = link_gbps * 1e9;
    if (pseq_rig_validate(&rig, msg))
        return cli_usage_error("%s", msg);

    pseq_sensor_timing_t t;
    pseq_sensor_range_t r;
    pseq_sensor_timing(c, &t);
    pseq_sensor_range(c, &r);
    if (fps > t.fps * (1 + 1e-12))
        return cli_usage_error("--fps %g: this configuration runs at most %.4g frames per second", fps, t.fps);
    /* The plot first: if it cannot be written, nothing is printed. */
    char png[4200] = "", svg[4200] = "";
    if (plot) {
        snprintf(png, sizeof png, "%s.png", plot);
        snprintf(svg, sizeof svg, "%s.svg", plot);
        const char *ins[] = { rig_path }, *outs[] = { png, svg };
        int distinct = cli_check_distinct_all(ins, 1, outs, 2);
        if (distinct != CLI_OK)
            return distinct;
        cli_remove_stale_temps(png);
        cli_remove_stale_temps(svg);
        if (fig5_plot(c, &rig.compare, png, svg, msg)) {
            cli_error("%s", msg);
            return CLI_FAILED;
        }
    }
    int rc = CLI_OK;
    if (json)
        rc = print_json(&rig, &t, &r);
    else
        print_text(&rig, &t, &r, fps, cameras ? (uint32_t)cameras : rig.camera_count);
    if (plot && !json)
        printf("\nFig. 5 written to %s and %s\n", png, svg);
    return rc;
}
