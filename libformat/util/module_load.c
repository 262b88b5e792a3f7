/* module_load.c — see module_load.h. */
#include "module_load.h"

#include <dlfcn.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

struct search {
    const pseq_module_spec_t *spec;
    char tried[1024]; /* the folders tried, for the message */
    char error[512];  /* why the last module found was refused */
};

/* The checked table of the module in the folder dir[0, dir_len), or NULL
 * (the folder listed as tried; why in s->error when the module is there).
 * `only_if_present`: a folder without the module is not worth naming. */
static const void *load_from(struct search *s, const char *dir, size_t dir_len, int only_if_present)
{
    const pseq_module_spec_t *spec = s->spec;
    char path[PATH_MAX];
    if (snprintf(path, sizeof path, "%.*s/%s", (int)dir_len, dir, spec->name) >= (int)sizeof path)
        return NULL;
    int present = access(path, R_OK) == 0;
    if (!present && only_if_present)
        return NULL;
    size_t used = strlen(s->tried);
    snprintf(s->tried + used, sizeof s->tried - used, "%s%.*s", used ? ", " : "", (int)dir_len, dir);
    if (!present)
        return NULL;
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        snprintf(s->error, sizeof s->error, "%s", dlerror());
        return NULL;
    }
    const pseq_module_head_t *t = dlsym(h, spec->symbol);
    if (t && t->size == spec->size && t->version == spec->version)
        return t;
    if (t)
        snprintf(s->error, sizeof s->error,
                 "%.300s: built for another version (table of %zu bytes, version %u; expected %zu, %u)", path,
                 t->size, t->version, spec->size, spec->version);
    else
        snprintf(s->error, sizeof s->error, "%.300s: no %.100s (built for another version)", path, spec->symbol);
    dlclose(h);
    return NULL;
}

/* Each folder of the ':'-separated list (empty entries skipped). */
static const void *load_from_list(struct search *s, const char *list)
{
    const void *t = NULL;
    for (const char *at = list; !t && *at;) {
        size_t n = strcspn(at, ":");
        if (n)
            t = load_from(s, at, n, 0);
        at += n + (at[n] == ':');
    }
    return t;
}

/* The build tree holding the running program: build_dir below its folder or
 * one of up to three folders above it. */
static const void *load_from_build_tree(struct search *s)
{
    char exe[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    const void *t = NULL;
    for (int up = 0; !t && n > 0 && up <= 3; up++) {
        exe[n] = 0;
        char *slash = strrchr(exe, '/');
        if (!slash)
            break;
        *slash = 0;
        n = (ssize_t)(slash - exe);
        char dir[PATH_MAX];
        int len = snprintf(dir, sizeof dir, "%s/%s", exe, s->spec->build_dir);
        if (len > 0 && len < (int)sizeof dir)
            t = load_from(s, dir, (size_t)len, 1);
    }
    return t;
}

const void *pseq_module_load(const pseq_module_spec_t *spec, char *why, size_t why_size)
{
    struct search s = { spec, "", "not found" };
    const char *env = getenv("PSEQ_MODULE_DIR");
    const void *t = env ? load_from_list(&s, env) : NULL;
    if (!t)
        t = load_from_build_tree(&s);
    if (!t)
        t = load_from(&s, spec->install_dir, strlen(spec->install_dir), 0);
    if (!t)
        snprintf(why, why_size, "the module %s could not be loaded (looked in %s): %s", spec->name, s.tried, s.error);
    return t;
}
