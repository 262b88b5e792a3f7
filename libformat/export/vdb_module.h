/* vdb_module.h — private: the table of entry points that the module
 * pseq-vdb.so (vdb_writer.cc) exports as PSEQ_VDB_MODULE_SYMBOL, and
 * vdb_module.c forwards pseq_vdb.h's functions to. Each entry has the
 * contract of the pseq_vdb.h function of the same name, except that the
 * module writes the file `file_path` it is given and nothing else:
 * vdb_module.c owns the temporary, its renaming into place and its removal
 * (pseq_output.h); `path` is the destination, for messages. */
#ifndef PSEQ_VDB_MODULE_H
#define PSEQ_VDB_MODULE_H

#include "pseq_vdb.h"

#define PSEQ_VDB_MODULE_NAME "pseq-vdb.so"
#define PSEQ_VDB_MODULE_SYMBOL "pseq_vdb_module_ops"
/* Bumped whenever an entry's contract changes without changing the table's
 * size (2: open takes the file to write; the C side owns the temporary). */
#define PSEQ_VDB_MODULE_VERSION 2u

typedef struct pseq_vdb_module_writer pseq_vdb_module_writer_t;

/* Size and version first, as every module table (module_load.h). */
typedef struct pseq_vdb_ops {
    size_t size;      /* sizeof(pseq_vdb_ops_t) of the module's build: checked on load */
    uint32_t version; /* PSEQ_VDB_MODULE_VERSION of the module's build: checked on load */
    pseq_result_t (*open)(pseq_vdb_module_writer_t **w, const char *path, const char *file_path, uint32_t flags);
    pseq_result_t (*add_grid)(pseq_vdb_module_writer_t *w, const pseq_vdb_grid_desc_t *desc, int *grid);
    pseq_result_t (*set_block)(pseq_vdb_module_writer_t *w, int grid, const int32_t origin[3], const uint32_t dims[3],
                               const float *values, const uint8_t *active);
    pseq_result_t (*set_voxels)(pseq_vdb_module_writer_t *w, int grid, const int32_t *ijk, const float *values,
                                size_t count);
    pseq_result_t (*meta_string)(pseq_vdb_module_writer_t *w, int grid, const char *key, const char *value);
    pseq_result_t (*meta_double)(pseq_vdb_module_writer_t *w, int grid, const char *key, double value);
    pseq_result_t (*meta_int)(pseq_vdb_module_writer_t *w, int grid, const char *key, int64_t value);
    pseq_result_t (*meta_vec3d)(pseq_vdb_module_writer_t *w, int grid, const char *key, const double value[3]);
    uint64_t (*active_voxels)(const pseq_vdb_module_writer_t *w, int grid);
    pseq_result_t (*finish)(pseq_vdb_module_writer_t *w);
    void (*close)(pseq_vdb_module_writer_t **w);
    const char *(*message)(const pseq_vdb_module_writer_t *w);
} pseq_vdb_ops_t;

#endif /* PSEQ_VDB_MODULE_H */
