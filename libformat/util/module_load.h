/* module_load.h — finding, opening and checking a libtool module: a heavy
 * C++ dependency (OpenImageIO, OpenVDB) kept out of the tools' start-up and
 * loaded on first use. The one loader of the tree (image I/O's pseq-oiio,
 * the VDB writer's pseq-vdb).
 *
 * A module exports one table of entry points whose first two fields are the
 * table's size and version as the module was built (pseq_module_head_t);
 * a table of another size or version is refused, so a module left from
 * another build is never called wrongly.
 *
 * Where, in this order: each folder of $PSEQ_MODULE_DIR (a ':'-separated
 * list); a build tree (`build_dir` below the folder of the running program
 * or of up to three folders above it); `install_dir`. The first module whose
 * table checks is used. */
#ifndef PSEQ_MODULE_LOAD_H
#define PSEQ_MODULE_LOAD_H

#include <stddef.h>
#include <stdint.h>

/* The fields every module table starts with. */
typedef struct pseq_module_head {
    size_t size;      /* sizeof the table in the module's build */
    uint32_t version; /* the table's version in the module's build */
} pseq_module_head_t;

/* What to load. */
typedef struct pseq_module_spec {
    const char *name;        /* file name, e.g. "pseq-vdb.so" */
    const char *symbol;      /* the table's symbol, e.g. "pseq_vdb_module_ops" */
    size_t size;             /* sizeof the table in this build */
    uint32_t version;        /* its version in this build */
    const char *build_dir;   /* below a build tree's top, e.g. "libformat/export/.libs" */
    const char *install_dir; /* the installed package library folder */
} pseq_module_spec_t;

/* The module's checked table, valid for the life of the process (a module
 * is never unloaded); NULL with one line in `why` (the folders tried and
 * dlerror's text, or what is wrong with the table found). */
const void *pseq_module_load(const pseq_module_spec_t *spec, char *why, size_t why_size);

#endif /* PSEQ_MODULE_LOAD_H */
