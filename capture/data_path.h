/* data_path.h — finding probeseq's data files (the default simulator scene
 * and its environment): $PSEQ_DATA_DIR, else the installed
 * $(pkgdatadir), else the source tree's data/ the tool was built from. */
#ifndef PSEQ_DATA_PATH_H
#define PSEQ_DATA_PATH_H

#include <stddef.h>

/* Write the path of data file `name` (e.g. "sim-scene.json") into buf and
 * return 1 if it exists there; otherwise write the first candidate and
 * return 0 (so an error can name where it looked). */
int pseq_data_file(const char *name, char *buf, size_t size);

#endif /* PSEQ_DATA_PATH_H */
