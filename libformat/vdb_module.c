/* vdb_module.c — pseq_vdb.h for C callers: loads the OpenVDB module
 * pseq-vdb.so (vdb_writer.cc) on the first pseq_vdb_open and forwards every
 * call to its table (vdb_module.h). Loading OpenVDB costs every command
 * that links it ~60 ms at start-up; this way only VDB exports pay. */
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>

#include "config.h"
#include "module_load.h"
#include "pseq_temp.h"
#include "vdb_module.h"

static pthread_once_t once = PTHREAD_ONCE_INIT;
static const pseq_vdb_ops_t *ops;
static char load_error[1024];

static void load(void)
{
    void *h = pseq_module_open(PSEQ_VDB_MODULE_NAME, "libformat/.libs", PSEQ_MODULE_INSTALL_DIR, load_error,
                               sizeof load_error);
    if (!h)
        return;
    const pseq_vdb_ops_t *t = dlsym(h, PSEQ_VDB_MODULE_SYMBOL);
    if (!t || t->size != sizeof(pseq_vdb_ops_t)) {
        snprintf(load_error, sizeof load_error, "%s: %s", PSEQ_VDB_MODULE_NAME,
                 t ? "built for another version of libpseq-export" : "no " PSEQ_VDB_MODULE_SYMBOL);
        dlclose(h);
        return;
    }
    ops = t;
}

/* A writer exists only if the module loaded, so the other entries need not
 * load it; with no writer they answer as pseq_vdb.h says for NULL. */
pseq_result_t pseq_vdb_open(pseq_vdb_writer_t **w, const char *path, uint32_t flags)
{
    if (!w)
        return PSEQ_ERR_INVALID_ARGUMENT;
    *w = NULL;
    pthread_once(&once, load);
    return ops ? ops->open(w, path, flags) : PSEQ_ERR_UNSUPPORTED;
}

pseq_result_t pseq_vdb_add_grid(pseq_vdb_writer_t *w, const pseq_vdb_grid_desc_t *desc, int *grid)
{
    return w ? ops->add_grid(w, desc, grid) : PSEQ_ERR_INVALID_ARGUMENT;
}

pseq_result_t pseq_vdb_set_block(pseq_vdb_writer_t *w, int grid, const int32_t origin[3], const uint32_t dims[3],
                                 const float *values, const uint8_t *active)
{
    return w ? ops->set_block(w, grid, origin, dims, values, active) : PSEQ_ERR_INVALID_ARGUMENT;
}

pseq_result_t pseq_vdb_set_voxels(pseq_vdb_writer_t *w, int grid, const int32_t *ijk, const float *values,
                                  size_t count)
{
    return w ? ops->set_voxels(w, grid, ijk, values, count) : PSEQ_ERR_INVALID_ARGUMENT;
}

pseq_result_t pseq_vdb_meta_string(pseq_vdb_writer_t *w, int grid, const char *key, const char *value)
{
    return w ? ops->meta_string(w, grid, key, value) : PSEQ_ERR_INVALID_ARGUMENT;
}

pseq_result_t pseq_vdb_meta_double(pseq_vdb_writer_t *w, int grid, const char *key, double value)
{
    return w ? ops->meta_double(w, grid, key, value) : PSEQ_ERR_INVALID_ARGUMENT;
}

pseq_result_t pseq_vdb_meta_int(pseq_vdb_writer_t *w, int grid, const char *key, int64_t value)
{
    return w ? ops->meta_int(w, grid, key, value) : PSEQ_ERR_INVALID_ARGUMENT;
}

pseq_result_t pseq_vdb_meta_vec3d(pseq_vdb_writer_t *w, int grid, const char *key, const double value[3])
{
    return w ? ops->meta_vec3d(w, grid, key, value) : PSEQ_ERR_INVALID_ARGUMENT;
}

uint64_t pseq_vdb_active_voxels(const pseq_vdb_writer_t *w, int grid)
{
    return w ? ops->active_voxels(w, grid) : 0;
}

/* The module writes its temporary only inside finish: registered for that
 * long, so that a signal removes it (pseq_temp.h). */
pseq_result_t pseq_vdb_finish(pseq_vdb_writer_t *w)
{
    if (!w)
        return PSEQ_ERR_INVALID_ARGUMENT;
    int ticket = pseq_temp_register(ops->temp_path(w));
    pseq_result_t rc = ops->finish(w);
    pseq_temp_forget(ticket);
    return rc;
}

void pseq_vdb_close(pseq_vdb_writer_t **w)
{
    if (w && *w)
        ops->close(w);
}

/* With no writer: why the module did not load, if it did not. */
const char *pseq_vdb_message(const pseq_vdb_writer_t *w)
{
    return w ? ops->message(w) : load_error;
}
