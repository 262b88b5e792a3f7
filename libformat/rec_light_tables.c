/* rec_light_tables.c — light-tables records: a probe volume's light sampling
 * set-up stored once (spec/format.md §6.11). The layout and the numbers are
 * checked here; what the tables mean is spec/environment1d.md §7. */
#include <assert.h>
#include <math.h>

#include "internal.h"

#define TABLES_FIXED 256
#define SOURCE_BYTES 40
#define MAX_SOURCES 64 /* §6.11; renderers use fewer */
#define UNIT_TOLERANCE 1e-6

static_assert(sizeof(pseq_light_source_t) == SOURCE_BYTES, "light source entry is 40 bytes");

/* Sizes of the five regions from the dimensions; 0 when they overflow or
 * exceed `room` bytes (the payload's size, so nothing larger is believed). */
static int region_sizes(const pseq_light_tables_t *t, uint64_t room, uint64_t len[5])
{
    if (t->count < 1 || t->count == UINT32_MAX || t->nu < 2 || t->nv < 1 || t->source_count > MAX_SOURCES)
        return 0;
    uint64_t tables = (uint64_t)t->count + 1, cells = (uint64_t)t->nu * t->nv; /* < 2^64 */
    if (cells > room / 4 / tables)
        return 0;
    len[0] = tables * cells * 4;
    len[1] = tables * t->nv * 4;
    len[2] = tables * 8;
    len[3] = (uint64_t)t->count * 8;
    len[4] = (uint64_t)t->source_count * SOURCE_BYTES;
    return 1;
}

static int finite_n(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

static int unit3(const double v[3])
{
    return finite_n(v, 3) && fabs(sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) - 1) <= UNIT_TOLERANCE;
}

/* A CDF of n floats: in [0, 1], non-decreasing, the last entry exactly 1
 * (what sampling by bisection relies on, spec/environment1d.md §7). */
static int cdf_ok(const float *c, uint64_t n)
{
    float prev = 0;
    for (uint64_t i = 0; i < n; i++) {
        if (!(c[i] >= prev && c[i] <= 1))
            return 0;
        prev = c[i];
    }
    return c[n - 1] == 1.0f;
}

/* The numbers of §6.11, for the writer and for pseq verify (typed_check). */
pseq_result_t values_light_tables(const pseq_light_tables_t *t, char *msg)
{
    if (!finite_n(t->origin, 3) || !unit3(t->axis) || !unit3(t->pole))
        return report(msg, PSEQ_ERR_CORRUPT, "axis origin, axis or pole is not finite, or not a unit vector");
    if (!isfinite(t->z_first) || !isfinite(t->z_last) || (t->count > 1 && !(t->z_last > t->z_first)))
        return report(msg, PSEQ_ERR_CORRUPT, "table positions %g .. %g m: not finite or not increasing", t->z_first,
                      t->z_last);
    if (!(t->global_weight >= 0 && t->global_weight < 1))
        return report(msg, PSEQ_ERR_CORRUPT, "global weight %g is not in [0, 1)", t->global_weight);
    if (t->subsamples < 1)
        return report(msg, PSEQ_ERR_CORRUPT, "subsamples is 0");
    uint32_t tables = t->count + 1;
    for (uint32_t j = 0; j < tables; j++) {
        if (!(isfinite(t->total[j]) && t->total[j] >= 0))
            return report(msg, PSEQ_ERR_CORRUPT, "table %u: weight %g is not finite and >= 0", j, t->total[j]);
        if (j < t->count && !(isfinite(t->power[j]) && t->power[j] >= 0))
            return report(msg, PSEQ_ERR_CORRUPT, "table %u: power %g is not finite and >= 0", j, t->power[j]);
        if (!cdf_ok(t->marginal + (size_t)j * t->nv, t->nv))
            return report(msg, PSEQ_ERR_CORRUPT, "table %u: the row CDF is not a CDF", j);
        for (uint32_t r = 0; r < t->nv; r++)
            if (!cdf_ok(t->conditional + ((size_t)j * t->nv + r) * t->nu, t->nu))
                return report(msg, PSEQ_ERR_CORRUPT, "table %u, row %u: the CDF is not a CDF", j, r);
    }
    for (uint32_t i = 0; i < t->source_count; i++) {
        const pseq_light_source_t *s = &t->sources[i];
        if (!finite_n(s->position, 3) || !(s->radius_rad > 0 && s->radius_rad < 1.5707963267948966) ||
            !(isfinite(s->power) && s->power >= 0))
            return report(msg, PSEQ_ERR_CORRUPT, "source %u: position not finite, radius %g rad not in (0, pi/2) or "
                          "power %g not >= 0", i, s->radius_rad, s->power);
    }
    return PSEQ_OK;
}

pseq_result_t pseq_write_light_tables(pseq_writer_t *w, const pseq_light_tables_t *t)
{
    uint64_t len[5];
    char msg[PSEQ_MESSAGE_SIZE];
    if (!w || !t || !region_sizes(t, UINT64_MAX, len) || !t->conditional || !t->marginal || !t->total ||
        !t->power || (t->source_count && !t->sources) || values_light_tables(t, msg))
        return PSEQ_ERR_INVALID_ARGUMENT;
    uint8_t f[TABLES_FIXED] = { 0 };
    layout_part_t parts[5] = {
        { t->conditional, len[0], 0 }, { t->marginal, len[1], 0 }, { t->total, len[2], 0 },
        { t->power, len[3], 0 },       { t->sources, len[4], 0 },
    };
    layout_place(TABLES_FIXED, parts, 5, 1);
    wr32(f + 0, TABLES_FIXED);
    wr32(f + 4, t->version);
    wr64(f + 8, t->volume_hash);
    wr64(f + 16, t->key);
    wr32(f + 24, t->count);
    wr32(f + 28, t->nu);
    wr32(f + 32, t->nv);
    wr32(f + 36, t->subsamples);
    for (int i = 0; i < 3; i++) {
        wrf64(f + 40 + 8 * i, t->origin[i]);
        wrf64(f + 64 + 8 * i, t->axis[i]);
        wrf64(f + 104 + 8 * i, t->pole[i]);
    }
    wrf64(f + 88, t->z_first);
    wrf64(f + 96, t->z_last);
    wrf64(f + 128, t->global_weight);
    wr32(f + 136, t->source_count);
    wr32(f + 140, t->flags);
    for (int i = 0; i < 5; i++)
        wr64(f + 144 + 8 * i, parts[i].offset);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(PSEQ_KIND_LIGHT_TABLES);
    h.codec = PSEQ_CODEC_NONE;
    return layout_append(w, &h, f, sizeof f, parts, 5);
}

pseq_result_t pseq_parse_light_tables(const pseq_payload_t *p, pseq_light_tables_t *t)
{
    uint32_t fixed;
    if (!t)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = payload_check_fixed(p, TABLES_FIXED, &fixed);
    if (rc)
        return rc;
    const uint8_t *d = p->data;
    memset(t, 0, sizeof *t);
    t->version = rd32(d + 4);
    t->volume_hash = rd64(d + 8);
    t->key = rd64(d + 16);
    t->count = rd32(d + 24);
    t->nu = rd32(d + 28);
    t->nv = rd32(d + 32);
    t->subsamples = rd32(d + 36);
    for (int i = 0; i < 3; i++) {
        t->origin[i] = rdf64(d + 40 + 8 * i);
        t->axis[i] = rdf64(d + 64 + 8 * i);
        t->pole[i] = rdf64(d + 104 + 8 * i);
    }
    t->z_first = rdf64(d + 88);
    t->z_last = rdf64(d + 96);
    t->global_weight = rdf64(d + 128);
    t->source_count = rd32(d + 136);
    t->flags = rd32(d + 140);
    uint64_t len[5], off[5];
    if (!region_sizes(t, p->size, len))
        return PSEQ_ERR_CORRUPT;
    for (int i = 0; i < 5; i++) {
        off[i] = rd64(d + 144 + 8 * i);
        if (off[i] < fixed || !payload_region_ok(p, off[i], len[i], 1))
            return PSEQ_ERR_CORRUPT;
        for (int k = 0; k < i; k++) /* no two regions overlap (empty ones cannot) */
            if (len[i] && len[k] && off[i] < off[k] + len[k] && off[k] < off[i] + len[i])
                return PSEQ_ERR_CORRUPT;
    }
    t->conditional = (const float *)(const void *)(d + off[0]);
    t->marginal = (const float *)(const void *)(d + off[1]);
    t->total = (const double *)(const void *)(d + off[2]);
    t->power = (const double *)(const void *)(d + off[3]);
    t->sources = (const pseq_light_source_t *)(const void *)(d + off[4]);
    return PSEQ_OK;
}
