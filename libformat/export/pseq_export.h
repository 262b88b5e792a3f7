/* pseq_export.h — the exports of libpseq-export as whole operations, so
 * that the pseq commands stay thin: probes to OpenEXR files, and output
 * names for numbered files. The file formats are written by pseq_exr.h and
 * pseq_vdb.h. */
#ifndef PSEQ_EXPORT_H
#define PSEQ_EXPORT_H

#include <stddef.h>
#include <stdint.h>

#include "pseq_exr.h"
#include "pseq_lighting_grid.h"
#include "pseq_probes.h"
#include "pseq_vdb.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Progress of a long operation: `done` of `total` steps. */
typedef void (*pseq_progress_fn)(void *user, uint64_t done, uint64_t total);

/* ---- numbered output names ---- */

/* How many frame-number slots `pattern` has: one printf conversion
 * %d / %0Nd / %Nd, or one run of '#' (N of them mean %0Nd); "%%" is a
 * literal '%'. Returns 0 or 1, or -1 for anything else (two slots, another
 * conversion). */
int pseq_output_pattern_slots(const char *pattern);

/* The name for `frame`: the pattern with its slot filled. PSEQ_ERR_INVALID_ARGUMENT
 * for a pattern without exactly one slot, PSEQ_ERR_BUFFER_TOO_SMALL if it does
 * not fit in `size` bytes. */
pseq_result_t pseq_output_name(const char *pattern, int64_t frame, char *out, size_t size);

/* ---- probes to OpenEXR ---- */

typedef struct pseq_export_exr_options {
    size_t size;               /* sizeof(pseq_export_exr_options_t) */
    const char *output;        /* one file (one probe, or multipart), or a pattern with one slot */
    int multipart;             /* every probe a part of one file */
    uint32_t mapping;          /* mapping written; 0: each probe's own */
    uint32_t width, height;    /* size written; 0: the probe's when the mapping is its own, else
                                  H×H for disc mappings and 2H×H for latlong, H the probe's height */
    int sample_border;         /* latlong with OpenEXR's LatLongMap pixel centres (resampled) */
    pseq_exr_options_t exr;    /* channel type, compression, threads, overwrite, comments */
    pseq_progress_fn progress; /* may be NULL */
    void *progress_user;
    pseq_preflight_fn preflight; /* asked with the estimate before any buffer or file; may be NULL */
    void *preflight_user;
} pseq_export_exr_options_t;
#define PSEQ_EXPORT_EXR_OPTIONS                                                                                   \
    { sizeof(pseq_export_exr_options_t), NULL, 0, 0, 0, 0, 0, PSEQ_EXR_OPTIONS, NULL, NULL, NULL, NULL }

/* Write the listed probes of `r` as OpenEXR. Probes whose mapping, size and
 * pixel centres stay as they are go out unchanged (half or float pixels
 * bit for bit); others are resampled area-correctly (pseq_image.h). Every
 * output is checked for existence before any is written; each appears only
 * when complete. `message` (512 bytes) says what failed, naming the file. */
pseq_result_t pseq_export_exr(pseq_reader_t *r, const pseq_probe_list_t *list, const pseq_export_exr_options_t *options,
                              char message[512]);

/* ---- volumes to OpenVDB ---- */

typedef struct pseq_export_vdb_options {
    size_t size;                 /* sizeof(pseq_export_vdb_options_t) */
    const char *output;
    int lighting;                /* 0: the probe volume over (u, v, z); 1: the world lighting volume */
    double spacing_m;            /* probe volume: slice spacing of the grid; 0: the volume's own when
                                    uniform (within 0.1%), else its mean spacing (resampled) */
    int64_t frame_first, frame_last; /* probe volume: slices kept */
    double z_first_m, z_last_m;
    uint32_t flags;              /* PSEQ_VDB_OVERWRITE, PSEQ_VDB_HALF */
    const pseq_lighting_t *lighting_grid; /* lighting: the baked grid (render/pseq_lighting.h) */
    const char *source;          /* recorded in the file's metadata; may be NULL */
    pseq_progress_fn progress;
    void *progress_user;
    pseq_preflight_fn preflight; /* asked with the estimate before the grid is built; may be NULL */
    void *preflight_user;
    double density;              /* lighting: > 0 adds a float grid `density` of this value (per metre)
                                    in every active voxel, so that Blender's and Houdini's default
                                    volume shaders render the volume; 0: no density grid */
} pseq_export_vdb_options_t;
#define PSEQ_EXPORT_VDB_OPTIONS                                                                           \
    { sizeof(pseq_export_vdb_options_t), NULL, 0, 0, INT64_MIN, INT64_MAX, -INFINITY, INFINITY, 0,     \
      NULL, NULL, NULL, NULL, NULL, NULL, 0 }

/* What an export wrote, for the command's summary. */
typedef struct pseq_export_vdb_report {
    uint32_t dims[3];
    uint64_t active_voxels;
    double voxel_m[3];
    /* lighting: each voxel's estimated quadrature error of `color`, relative
     * (pseq_lighting_t), when the lookup allows one (error_estimated) */
    int error_estimated;
    double error_max, error_mean, tolerance;
    uint64_t above_tolerance;
} pseq_export_vdb_report_t;

/* Write the first volume record of `r` as OpenVDB: either grid `radiance`
 * (Vec3f) over (u, v, z) index space, or the lighting volume: `color`
 * (irradiance) and `sh_0` .. `sh_8` (Vec3f), with transforms, class and
 * vector_type metadata (README, "pseq export vdb"). PSEQ_ERR_NOT_FOUND when
 * the file holds no volume. */
pseq_result_t pseq_export_vdb(pseq_reader_t *r, const pseq_export_vdb_options_t *options,
                              pseq_export_vdb_report_t *report, char message[512]);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_EXPORT_H */
