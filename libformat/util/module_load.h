/* module_load.h — private to libpseq-export: finding and opening a
 * libtool module (a heavy C++ dependency kept out of the pseq tool's
 * start-up) by name, in this order: $PSEQ_MODULE_DIR; a build tree (the
 * module's .libs folder below the folder of the running program or of up
 * to three folders above it); the install folder. */
#ifndef PSEQ_MODULE_LOAD_H
#define PSEQ_MODULE_LOAD_H

#include <stddef.h>

/* dlopen's handle of `name` (e.g. "pseq-vdb.so"), looked for in
 * `build_dir` (relative to a build tree's top, e.g. "libformat/.libs") and
 * `install_dir`; NULL with the folders tried and dlerror's text in `why`. */
void *pseq_module_open(const char *name, const char *build_dir, const char *install_dir, char *why,
                       size_t why_size);

#endif /* PSEQ_MODULE_LOAD_H */
