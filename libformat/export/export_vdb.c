/* export_vdb.c — `pseq export vdb`: the probe volume over (u, v, z) index
 * space, or the world lighting volume around the path, as OpenVDB grids
 * (pseq_export.h, pseq_vdb.h). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/message.h"
#include "pseq_export.h"
#include "pseq_mapping.h"
#include "pseq_sh.h"
#include "volume_slices.h"
#include "z_resample.h"

#define MAX_SLICES (1u << 20)

/* The writer's message (it names the file), or, with no writer (the
 * OpenVDB module did not load), the output and why. */
static void vdb_error(char *message, pseq_result_t code, const pseq_vdb_writer_t *w, const char *output)
{
    if (w && *pseq_vdb_message(w))
        pseq_say(message, PSEQ_MESSAGE_SIZE, code, "%s", pseq_vdb_message(w));
    else
        pseq_say(message, PSEQ_MESSAGE_SIZE, code, "%s: %s", output, *pseq_vdb_message(NULL) ? pseq_vdb_message(NULL) : pseq_strerror(code));
}

/* Metadata every export carries, on the file and on each grid. */
static pseq_result_t common_meta(pseq_vdb_writer_t *w, int grid, const pseq_volume_t *v, const char *source)
{
    pseq_result_t rc = pseq_vdb_meta_string(w, grid, "pseq:software", pseq_version_string());
    if (!rc && source)
        rc = pseq_vdb_meta_string(w, grid, "pseq:source", source);
    if (!rc)
        rc = pseq_vdb_meta_vec3d(w, grid, "pseq:axis_origin", v->axis_origin);
    if (!rc)
        rc = pseq_vdb_meta_vec3d(w, grid, "pseq:axis_direction", v->axis_direction);
    if (!rc)
        rc = pseq_vdb_meta_string(w, grid, "pseq:units", "metres; linear scene radiance");
    return rc;
}

/* The pre-flight question (pseq_export_vdb_options_t.preflight): PSEQ_OK
 * to go on, PSEQ_ERR_LIMIT with the caller's line in `message`. */
static pseq_result_t ask_preflight(const pseq_export_vdb_options_t *o, double memory_bytes, double output_bytes,
                                   char *message)
{
    pseq_estimate_t e = { memory_bytes, output_bytes, o->output };
    return o->preflight && o->preflight(o->preflight_user, &e, message, PSEQ_MESSAGE_SIZE) ? PSEQ_ERR_LIMIT : PSEQ_OK;
}

/* The probe volume's estimate: OpenVDB holds every voxel as a Vec3f in
 * dense leaves (8³ voxels and their masks, about 5% more) until the file
 * is written; the file has 3 floats or halves per voxel at most. */
static pseq_result_t probe_volume_preflight(const pseq_volume_t *v, const pseq_export_vdb_options_t *o,
                                            uint32_t slices, char *message)
{
    double voxels = (double)v->width * v->height * slices;
    double slice_buffers = (double)v->width * v->height * (v->channels + 3) * sizeof(float);
    return ask_preflight(o, voxels * 3 * sizeof(float) * 1.05 + slice_buffers,
                         voxels * 3 * (o->flags & PSEQ_VDB_HALF ? 2 : sizeof(float)), message);
}

/* The probe volume: voxel (i, j, k) is pixel column i, row H−1−j (so that
 * y grows upwards, as the images' v falls), slice k. */
static pseq_result_t probe_volume(pseq_reader_t *r, const pseq_volume_t *v, const pseq_export_vdb_options_t *o,
                                  pseq_export_vdb_report_t *rep, char *message)
{
    const char *path = pseq_reader_path(r);
    uint32_t *kept = malloc(v->count * sizeof *kept), n = 0;
    if (!kept)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory", path);
    for (uint32_t k = 0; k < v->count; k++) {
        const pseq_volume_entry_t *e = &v->entries[k];
        if (e->z >= o->z_first_m && e->z <= o->z_last_m && e->frame >= o->frame_first && e->frame <= o->frame_last)
            kept[n++] = k;
    }
    if (n == 0) {
        free(kept);
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "%s: the chosen frames and positions keep no slice of the volume",
                    path);
    }
    /* A grid's transform is affine: z must be uniform. Slices that are not
     * (within 0.1%) are resampled at their mean spacing, or at the one asked for. */
    double mean;
    double deviation = z_spacing_deviation(v->entries, kept[0], kept[n - 1], &mean);
    int contiguous = kept[n - 1] - kept[0] + 1 == n;
    double spacing = o->spacing_m > 0 ? o->spacing_m : (n > 1 && (deviation > 1e-3 || !contiguous) ? mean : 0);
    z_plan_t plan;
    pseq_result_t rc = spacing > 0 ? z_plan_make(v->entries, kept[0], kept[n - 1], spacing, MAX_SLICES, &plan)
                                   : z_plan_subset(v->entries, kept, n, &plan);
    free(kept);
    if (rc)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: %s planning the grid's slices", path,
                    rc == PSEQ_ERR_LIMIT ? "too many slices" : "out of memory");
    if ((rc = probe_volume_preflight(v, o, plan.count, message))) {
        z_plan_free(&plan);
        return rc;
    }
    double dz = plan.count > 1 ? (plan.entries[plan.count - 1].z - plan.entries[0].z) / (plan.count - 1) : 1.0;
    double z0 = plan.entries[0].z;

    pseq_vdb_writer_t *w = NULL;
    int grid = -1;
    rc = pseq_vdb_open(&w, o->output, o->flags);
    pseq_vdb_grid_desc_t d = { "radiance", 3, PSEQ_VDB_UNKNOWN, PSEQ_VDB_VEC_INVARIANT,
                               { 1.0 / v->width, 0, 0, 0.5 / v->width,
                                 0, 1.0 / v->height, 0, 0.5 / v->height,
                                 0, 0, dz, z0,
                                 0, 0, 0, 1 } };
    if (!rc)
        rc = pseq_vdb_add_grid(w, &d, &grid);
    for (int g = -1; g <= grid && !rc; g++) {
        rc = common_meta(w, g, v, o->source);
        if (!rc)
            rc = pseq_vdb_meta_string(w, g, "pseq:content", "probe volume I(u, v, z)");
        if (!rc)
            rc = pseq_vdb_meta_string(w, g, "pseq:mapping", pseq_mapping_name(v->mapping));
        if (!rc)
            rc = pseq_vdb_meta_string(w, g, "pseq:index_space",
                                      "x: pixel column, u = (x + 0.5)/width; y: pixel row counted from the bottom, "
                                      "v = 1 - (y + 0.5)/height (v of spec/conventions.md, row 0 at the top); z: "
                                      "slice, z_m = z_first_m + z * spacing_m along the capture axis");
        if (!rc)
            rc = pseq_vdb_meta_int(w, g, "pseq:width", v->width);
        if (!rc)
            rc = pseq_vdb_meta_int(w, g, "pseq:height", v->height);
        if (!rc)
            rc = pseq_vdb_meta_int(w, g, "pseq:slices", plan.count);
        if (!rc)
            rc = pseq_vdb_meta_double(w, g, "pseq:z_first_m", z0);
        if (!rc)
            rc = pseq_vdb_meta_double(w, g, "pseq:spacing_m", dz);
        if (!rc)
            rc = pseq_vdb_meta_int(w, g, "pseq:resampled_along_axis", spacing > 0);
    }
    size_t pixels = (size_t)v->width * v->height;
    float *slice = malloc(pixels * v->channels * sizeof(float)), *flipped = malloc(pixels * 3 * sizeof(float));
    slice_cache_t cache;
    slice_cache_init(&cache, v);
    if (!rc && (!slice || !flipped))
        rc = PSEQ_ERR_OUT_OF_MEMORY;
    for (uint32_t k = 0; k < plan.count && !rc; k++) {
        if ((rc = slice_compose(&cache, &plan, k, slice)))
            break;
        for (uint32_t y = 0; y < v->height; y++)
            for (uint32_t x = 0; x < v->width; x++)
                for (uint32_t c = 0; c < 3; c++)
                    flipped[3 * ((size_t)(v->height - 1 - y) * v->width + x) + c] =
                        slice[v->channels * ((size_t)y * v->width + x) + (c < v->channels ? c : 0)];
        int32_t origin[3] = { 0, 0, (int32_t)k };
        uint32_t dims[3] = { v->width, v->height, 1 };
        rc = pseq_vdb_set_block(w, grid, origin, dims, flipped, NULL);
        if (o->progress)
            o->progress(o->progress_user, k + 1, plan.count);
    }
    if (!rc)
        rc = pseq_vdb_finish(w);
    if (rc)
        vdb_error(message, rc, w, o->output);
    if (rep && !rc) {
        rep->dims[0] = v->width;
        rep->dims[1] = v->height;
        rep->dims[2] = plan.count;
        rep->active_voxels = pseq_vdb_active_voxels(w, grid);
        rep->voxel_m[0] = 1.0 / v->width;
        rep->voxel_m[1] = 1.0 / v->height;
        rep->voxel_m[2] = dz;
    }
    pseq_vdb_close(&w);
    slice_cache_free(&cache);
    free(slice);
    free(flipped);
    z_plan_free(&plan);
    return rc;
}

/* The optional `density` grid of the lighting volume: a float fog volume
 * (OpenVDB's GRID_FOG_VOLUME class, as Blender and Houdini expect a density
 * to be) on the same transform and active voxels as `color`, each voxel
 * o->density. Blender's default volume material (Principled Volume, its
 * Density Attribute "density") and Houdini's default volume shader render
 * nothing without one. `values` has room for L->count × 3 floats. */
static pseq_result_t density_grid(pseq_vdb_writer_t *w, const pseq_lighting_t *L, const pseq_volume_t *v,
                                  const pseq_export_vdb_options_t *o, float *values)
{
    double s = L->voxel_m;
    pseq_vdb_grid_desc_t d = { "density", 1, PSEQ_VDB_FOG_VOLUME, PSEQ_VDB_VEC_INVARIANT,
                               { s, 0, 0, L->origin[0], 0, s, 0, L->origin[1], 0, 0, s, L->origin[2], 0, 0, 0, 1 } };
    int grid;
    pseq_result_t rc = pseq_vdb_add_grid(w, &d, &grid);
    if (!rc)
        rc = common_meta(w, grid, v, o->source);
    if (!rc)
        rc = pseq_vdb_meta_string(w, grid, "pseq:content",
                                  "constant density (per metre) in the active voxels, pseq export vdb --density: "
                                  "for default volume shaders, not measured");
    for (uint64_t q = 0; q < L->count; q++)
        values[q] = (float)o->density;
    if (!rc)
        rc = pseq_vdb_set_voxels(w, grid, L->ijk, values, L->count);
    return rc;
}

/* The lighting volume: irradiance as `color`, the SH coefficients as
 * sh_0 .. sh_8, all Vec3f, invariant, in world metres; with o->density,
 * also `density` (density_grid). */
static pseq_result_t lighting_volume(pseq_reader_t *r, const pseq_volume_t *v, const pseq_export_vdb_options_t *o,
                                     pseq_export_vdb_report_t *rep, char *message)
{
    (void)r;
    if (!o->lighting_grid)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "lighting volume: no baked grid");
    const pseq_lighting_t L = *o->lighting_grid;
    pseq_result_t rc;
    double s = L.voxel_m;
    pseq_vdb_grid_desc_t d = { "color", 3, PSEQ_VDB_UNKNOWN, PSEQ_VDB_VEC_INVARIANT,
                               { s, 0, 0, L.origin[0], 0, s, 0, L.origin[1], 0, 0, s, L.origin[2], 0, 0, 0, 1 } };
    pseq_vdb_writer_t *w = NULL;
    int grids[1 + PSEQ_SH_COUNT];
    char names[PSEQ_SH_COUNT][16];
    float *values = malloc((L.count ? L.count : 1) * 3 * sizeof(float));
    rc = values ? pseq_vdb_open(&w, o->output, o->flags) : PSEQ_ERR_OUT_OF_MEMORY;
    for (int g = 0; g <= PSEQ_SH_COUNT && !rc; g++) {
        if (g > 0) {
            snprintf(names[g - 1], sizeof names[g - 1], "sh_%d", g - 1);
            d.name = names[g - 1];
        }
        rc = pseq_vdb_add_grid(w, &d, &grids[g]);
        if (!rc)
            rc = common_meta(w, grids[g], v, o->source);
        if (!rc && g == 0) {
            rc = pseq_vdb_meta_string(w, grids[g], "pseq:content",
                                      "irradiance averaged over surface orientations: (1/4) integral of L over the "
                                      "sphere, = pi x mean radiance (W/m^2 for radiance in W/(m^2 sr))");
            if (!rc)
                rc = pseq_vdb_set_voxels(w, grids[g], L.ijk, L.irradiance, L.count);
        } else if (!rc) {
            int l, m;
            pseq_sh_degree_order(g - 1, &l, &m);
            rc = pseq_vdb_meta_string(w, grids[g], "pseq:content",
                                      "spherical-harmonic coefficient L_lm of the incident radiance, per channel");
            if (!rc)
                rc = pseq_vdb_meta_int(w, grids[g], "pseq:sh_l", l);
            if (!rc)
                rc = pseq_vdb_meta_int(w, grids[g], "pseq:sh_m", m);
            if (!rc)
                rc = pseq_vdb_meta_double(w, grids[g], "pseq:sh_cosine_factor", pseq_sh_cosine_factor(g - 1));
            for (uint64_t q = 0; q < L.count; q++)
                for (int c = 0; c < 3; c++)
                    values[3 * q + c] = L.sh[(PSEQ_SH_COUNT * q + (uint64_t)(g - 1)) * 3 + c];
            if (!rc)
                rc = pseq_vdb_set_voxels(w, grids[g], L.ijk, values, L.count);
        }
    }
    if (!rc && o->density > 0)
        rc = density_grid(w, &L, v, o, values);
    if (!rc)
        rc = common_meta(w, -1, v, o->source);
    if (!rc)
        rc = pseq_vdb_meta_string(w, -1, "pseq:content", "world-space lighting volume around the capture path");
    if (!rc)
        rc = pseq_vdb_meta_string(w, -1, "pseq:sh_basis",
                                  "real SH of order 2, Ramamoorthi & Hanrahan 2001 without Condon-Shortley phase, "
                                  "world axes: sh_0 0.282095; sh_1 0.488603 y; sh_2 0.488603 z; sh_3 0.488603 x; "
                                  "sh_4 1.092548 xy; sh_5 1.092548 yz; sh_6 0.315392 (3z^2-1); sh_7 1.092548 xz; "
                                  "sh_8 0.546274 (x^2-y^2). Irradiance E(n) = sum pseq:sh_cosine_factor * sh_i * Y_i(n)");
    if (!rc)
        rc = pseq_vdb_meta_string(w, -1, "pseq:lookup", "reprojected environment1D lookup (paper Eq. 5)");
    if (!rc)
        rc = pseq_vdb_meta_double(w, -1, "pseq:voxel_m", L.voxel_m);
    if (!rc)
        rc = pseq_vdb_meta_double(w, -1, "pseq:radius_m", L.radius_m);
    if (!rc)
        rc = pseq_vdb_meta_int(w, -1, "pseq:directions", L.directions);
    if (!rc && L.error_estimated)
        rc = pseq_vdb_meta_double(w, -1, "pseq:color_error_max", L.error_max);
    if (!rc)
        rc = pseq_vdb_finish(w);
    if (rc)
        vdb_error(message, rc, w, o->output);
    if (rep && !rc) {
        memcpy(rep->dims, L.dims, sizeof rep->dims);
        rep->active_voxels = L.count;
        rep->voxel_m[0] = rep->voxel_m[1] = rep->voxel_m[2] = L.voxel_m;
        rep->error_estimated = L.error_estimated;
        rep->error_max = L.error_max;
        rep->error_mean = L.error_mean;
        rep->tolerance = L.tolerance;
        rep->above_tolerance = L.above_tolerance;
    }
    pseq_vdb_close(&w);
    free(values);
    return rc;
}

pseq_result_t pseq_export_vdb(pseq_reader_t *r, const pseq_export_vdb_options_t *o, pseq_export_vdb_report_t *rep,
                              char message[PSEQ_MESSAGE_SIZE])
{
    message[0] = 0;
    if (!r || !o || o->size != sizeof *o || !o->output)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "export vdb: bad arguments");
    const char *path = pseq_reader_path(r);
    size_t i;
    if (pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i) != PSEQ_OK)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND,
                    pseq_reader_find(r, PSEQ_KIND_VOLUME_CODED, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i) == PSEQ_OK
                        ? "%s: holds a coded volume only; decode it first (pseq convert --volume-codec none)"
                        : "%s: holds no probe volume (run pseq assemble first)",
                    path);
    pseq_payload_t p;
    pseq_volume_t v;
    pseq_result_t rc = pseq_reader_load(r, i, &p);
    if (rc)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: %s", path, pseq_reader_message(r));
    if ((rc = pseq_parse_volume(&p, &v)))
        pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: volume record %zu: %s", path, i, pseq_strerror(rc));
    else
        rc = o->lighting ? lighting_volume(r, &v, o, rep, message) : probe_volume(r, &v, o, rep, message);
    pseq_payload_release(r, &p);
    return rc;
}
