/* data_path.c — where data files are found (see data_path.h). */
#include "data_path.h"

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#ifndef PSEQ_PKGDATADIR
#define PSEQ_PKGDATADIR "/usr/local/share/probeseq"
#endif
#ifndef PSEQ_SRCDATADIR
#define PSEQ_SRCDATADIR "data"
#endif

int pseq_data_file(const char *name, char *buf, size_t size)
{
    const char *env = getenv("PSEQ_DATA_DIR");
    const char *dirs[3] = { env && *env ? env : NULL, PSEQ_PKGDATADIR, PSEQ_SRCDATADIR };
    int first = -1;
    for (int i = 0; i < 3; i++) {
        if (!dirs[i])
            continue;
        if (first < 0)
            first = i;
        snprintf(buf, size, "%s/%s", dirs[i], name);
        if (access(buf, R_OK) == 0)
            return 1;
        if (i == 0)
            break; /* an explicit PSEQ_DATA_DIR is the only place looked */
    }
    snprintf(buf, size, "%s/%s", dirs[first], name);
    return 0;
}
