/* vdb_module.c — pseq_vdb.h for C callers: loads the OpenVDB module
 * pseq-vdb.so (vdb_writer.cc) on the first pseq_vdb_open and forwards every
 * call to its table (vdb_module.h). Loading OpenVDB costs every command
 * that links it ~60 ms at start-up; this way only VDB exports pay. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>

#include "config.h"
#include "libformat/util/module_load.h"
#include "pseq_output.h"
#include "vdb_module.h"

static pthread_once_t once = PTHREAD_ONCE_INIT;
static const pseq_vdb_ops_t *ops;
static char load_error[1024];

static void load(void)
{
    static const pseq_module_spec_t spec = { PSEQ_VDB_MODULE_NAME, PSEQ_VDB_MODULE_SYMBOL, sizeof(pseq_vdb_ops_t),
                                             PSEQ_VDB_MODULE_VERSION, "libformat/export/.libs",
                                             PSEQ_MODULE_INSTALL_DIR };
    ops = pseq_module_load(&spec, load_error, sizeof load_error);
}

/* The C side of a writer: the module's writer, and the temporary file it
 * writes, renamed into place once complete or removed (pseq_output.h). */
struct pseq_vdb_writer {
    pseq_vdb_module_writer_t *m;
    pseq_output_t out;
    int committed;
    char message[PSEQ_MESSAGE_SIZE]; /* ours; else the module's */
};

/* A writer exists only if the module loaded, so the other entries need not
 * load it; with no writer they answer as pseq_vdb.h says for NULL. */
pseq_result_t pseq_vdb_open(pseq_vdb_writer_t **out, const char *path, uint32_t flags)
{
    if (!out)
        return PSEQ_ERR_INVALID_ARGUMENT;
    *out = NULL;
    pthread_once(&once, load);
    if (!ops)
        return PSEQ_ERR_UNSUPPORTED;
    pseq_vdb_writer_t *w = calloc(1, sizeof *w);
    if (!w)
        return PSEQ_ERR_OUT_OF_MEMORY;
    *out = w;
    pseq_result_t rc = pseq_output_begin(&w->out, path, (flags & PSEQ_VDB_OVERWRITE) != 0, 0, w->message);
    if (rc)
        return rc;
    struct stat st;
    if (!(flags & PSEQ_VDB_OVERWRITE) && stat(path, &st) == 0) {
        if (snprintf(w->message, sizeof w->message, "%s: exists (not overwriting it)", path) >= (int)sizeof w->message)
            w->message[sizeof w->message - 1] = 0; /* cut, still one line */
        return PSEQ_ERR_EXISTS;
    }
    return ops->open(&w->m, path, w->out.tmp, flags);
}

pseq_result_t pseq_vdb_add_grid(pseq_vdb_writer_t *w, const pseq_vdb_grid_desc_t *desc, int *grid)
{
    return w && w->m ? ops->add_grid(w->m, desc, grid) : PSEQ_ERR_INVALID_ARGUMENT;
}

pseq_result_t pseq_vdb_set_block(pseq_vdb_writer_t *w, int grid, const int32_t origin[3], const uint32_t dims[3],
                                 const float *values, const uint8_t *active)
{
    return w && w->m ? ops->set_block(w->m, grid, origin, dims, values, active) : PSEQ_ERR_INVALID_ARGUMENT;
}

pseq_result_t pseq_vdb_set_voxels(pseq_vdb_writer_t *w, int grid, const int32_t *ijk, const float *values,
                                  size_t count)
{
    return w && w->m ? ops->set_voxels(w->m, grid, ijk, values, count) : PSEQ_ERR_INVALID_ARGUMENT;
}

pseq_result_t pseq_vdb_meta_string(pseq_vdb_writer_t *w, int grid, const char *key, const char *value)
{
    return w && w->m ? ops->meta_string(w->m, grid, key, value) : PSEQ_ERR_INVALID_ARGUMENT;
}

pseq_result_t pseq_vdb_meta_double(pseq_vdb_writer_t *w, int grid, const char *key, double value)
{
    return w && w->m ? ops->meta_double(w->m, grid, key, value) : PSEQ_ERR_INVALID_ARGUMENT;
}

pseq_result_t pseq_vdb_meta_int(pseq_vdb_writer_t *w, int grid, const char *key, int64_t value)
{
    return w && w->m ? ops->meta_int(w->m, grid, key, value) : PSEQ_ERR_INVALID_ARGUMENT;
}

pseq_result_t pseq_vdb_meta_vec3d(pseq_vdb_writer_t *w, int grid, const char *key, const double value[3])
{
    return w && w->m ? ops->meta_vec3d(w->m, grid, key, value) : PSEQ_ERR_INVALID_ARGUMENT;
}

uint64_t pseq_vdb_active_voxels(const pseq_vdb_writer_t *w, int grid)
{
    return w && w->m ? ops->active_voxels(w->m, grid) : 0;
}

pseq_result_t pseq_vdb_finish(pseq_vdb_writer_t *w)
{
    if (!w || !w->m)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (w->committed)
        return PSEQ_ERR_STATE;
    pseq_result_t rc = ops->finish(w->m);
    if (rc == PSEQ_ERR_STATE)
        return rc; /* finished before: the file is not ours to touch again */
    w->committed = 1;
    if (rc) {
        pseq_output_abort(&w->out);
        return rc;
    }
    return pseq_output_commit(&w->out, 1, w->message);
}

void pseq_vdb_close(pseq_vdb_writer_t **pw)
{
    if (!pw || !*pw)
        return;
    pseq_vdb_writer_t *w = *pw;
    *pw = NULL;
    if (!w->committed)
        pseq_output_abort(&w->out); /* never finished: no file */
    if (w->m)
        ops->close(&w->m);
    free(w);
}

/* With no writer: why the module did not load, if it did not. */
const char *pseq_vdb_message(const pseq_vdb_writer_t *w)
{
    if (!w)
        return load_error;
    return w->message[0] || !w->m ? w->message : ops->message(w->m);
}
