/* pseq_vdb.h — writing OpenVDB files from C, part of libpseq-export. The
 * one C++ file that includes OpenVDB is vdb_writer.cc; no C++ type crosses
 * this header and every entry point catches every exception.
 *
 * OpenVDB itself is the module pseq-vdb.so, loaded on the first
 * pseq_vdb_open (PSEQ_ERR_UNSUPPORTED, with *w NULL and the reason in
 * pseq_vdb_message(NULL), if it cannot be).
 *
 * A writer collects grids in memory (OpenVDB builds a tree), then writes
 * them at finish under "<path>.tmp-<pid>" (every write and the close
 * checked) and renames the file into place (pseq_output.h);
 * a writer closed unfinished leaves nothing behind. */
#ifndef PSEQ_VDB_H
#define PSEQ_VDB_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Grid classes and vector types, with OpenVDB's values (openvdb/Types.h);
 * they are stored as the "class" and "vector_type" metadata of a grid. */
enum { PSEQ_VDB_UNKNOWN = 0, PSEQ_VDB_LEVEL_SET = 1, PSEQ_VDB_FOG_VOLUME = 2, PSEQ_VDB_STAGGERED = 3 };
enum {
    PSEQ_VDB_VEC_INVARIANT = 0,             /* colours, coefficients: no change under the transform */
    PSEQ_VDB_VEC_COVARIANT = 1,
    PSEQ_VDB_VEC_COVARIANT_NORMALIZE = 2,
    PSEQ_VDB_VEC_CONTRAVARIANT_RELATIVE = 3,
    PSEQ_VDB_VEC_CONTRAVARIANT_ABSOLUTE = 4
};

#define PSEQ_VDB_OVERWRITE 0x1u /* the rename may replace an existing file */
#define PSEQ_VDB_HALF 0x2u      /* store float values as half (smaller files) */

typedef struct pseq_vdb_grid_desc {
    const char *name;
    uint32_t components;       /* 1: a float grid; 3: a Vec3f grid */
    uint32_t grid_class;       /* PSEQ_VDB_* class */
    uint32_t vector_type;      /* PSEQ_VDB_VEC_*, for 3 components */
    double index_to_world[16]; /* affine map, row-major, column vectors: world = M·(i, j, k, 1) */
} pseq_vdb_grid_desc_t;

typedef struct pseq_vdb_writer pseq_vdb_writer_t;

/* Start a file at `path` (PSEQ_VDB_* flags). PSEQ_ERR_EXISTS if it exists
 * and may not be replaced. *w is set even on failure (unless memory ran
 * out) for pseq_vdb_message; close it in every case. */
pseq_result_t pseq_vdb_open(pseq_vdb_writer_t **w, const char *path, uint32_t flags);

/* Add an empty grid; *grid receives its number for the calls below. */
pseq_result_t pseq_vdb_add_grid(pseq_vdb_writer_t *w, const pseq_vdb_grid_desc_t *desc, int *grid);

/* Set a dense block of voxels active with the given values: voxel
 * origin + (x, y, z) takes values[((z·dims[1] + y)·dims[0] + x)·components ...].
 * `active` (optional, same order, one byte per voxel) leaves voxels with 0
 * untouched. */
pseq_result_t pseq_vdb_set_block(pseq_vdb_writer_t *w, int grid, const int32_t origin[3], const uint32_t dims[3],
                                 const float *values, const uint8_t *active);

/* Set `count` scattered voxels active: voxel ijk[3n..3n+2] takes
 * values[n·components ...]. */
pseq_result_t pseq_vdb_set_voxels(pseq_vdb_writer_t *w, int grid, const int32_t *ijk, const float *values,
                                  size_t count);

/* Metadata of a grid, or of the file for grid -1. */
pseq_result_t pseq_vdb_meta_string(pseq_vdb_writer_t *w, int grid, const char *key, const char *value);
pseq_result_t pseq_vdb_meta_double(pseq_vdb_writer_t *w, int grid, const char *key, double value);
pseq_result_t pseq_vdb_meta_int(pseq_vdb_writer_t *w, int grid, const char *key, int64_t value);
pseq_result_t pseq_vdb_meta_vec3d(pseq_vdb_writer_t *w, int grid, const char *key, const double value[3]);

/* Active voxels of a grid so far. */
uint64_t pseq_vdb_active_voxels(const pseq_vdb_writer_t *w, int grid);

/* Write every grid and rename the file into place. */
pseq_result_t pseq_vdb_finish(pseq_vdb_writer_t *w);
/* Free the writer (NULL accepted) and set *w to NULL. */
void pseq_vdb_close(pseq_vdb_writer_t **w);
/* What went wrong, naming the file; "" if nothing. For NULL: why the module
 * did not load, or "". Borrowed. */
const char *pseq_vdb_message(const pseq_vdb_writer_t *w);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_VDB_H */
