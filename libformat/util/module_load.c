/* module_load.c — see module_load.h. */
#include "module_load.h"

#include <dlfcn.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* dlopen dir/name; on failure, add dir to the list of folders tried. */
static void *open_in(const char *dir, const char *name, char *tried, size_t tried_size, char *error,
                     size_t error_size)
{
    char path[PATH_MAX];
    if (snprintf(path, sizeof path, "%s/%s", dir, name) >= (int)sizeof path)
        return NULL;
    void *h = access(path, R_OK) == 0 ? dlopen(path, RTLD_NOW | RTLD_LOCAL) : NULL;
    if (!h) {
        size_t used = strlen(tried);
        snprintf(tried + used, tried_size - used, "%s%s", used ? ", " : "", dir);
        if (access(path, R_OK) == 0) /* present but unloadable: say why */
            snprintf(error, error_size, "%s", dlerror());
    }
    return h;
}

void *pseq_module_open(const char *name, const char *build_dir, const char *install_dir, char *why,
                       size_t why_size)
{
    char tried[1024] = "", error[512] = "not found";
    void *h = NULL;
    const char *env = getenv("PSEQ_MODULE_DIR");
    if (env && *env)
        h = open_in(env, name, tried, sizeof tried, error, sizeof error);
    char exe[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    for (int up = 0; !h && n > 0 && up <= 3; up++) {
        exe[n] = 0;
        char *slash = strrchr(exe, '/');
        if (!slash)
            break;
        *slash = 0;
        n = (ssize_t)(slash - exe);
        char dir[PATH_MAX];
        if (snprintf(dir, sizeof dir, "%s/%s", exe, build_dir) < (int)sizeof dir) {
            char path[PATH_MAX + 64];
            snprintf(path, sizeof path, "%s/%s", dir, name);
            if (access(path, R_OK) == 0) /* only build trees are listed as tried */
                h = open_in(dir, name, tried, sizeof tried, error, sizeof error);
        }
    }
    if (!h)
        h = open_in(install_dir, name, tried, sizeof tried, error, sizeof error);
    if (!h)
        snprintf(why, why_size, "the module %s could not be loaded (looked in %s): %s", name, tried, error);
    return h;
}
