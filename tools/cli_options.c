/* cli_options.c — every command's options through getopt_long (cli.h,
 * "Options"), with getopt's own messages off and ours, one line each, in
 * their place. */
#include <stdio.h>
#include <string.h>

#include "cli.h"

/* getopt's option string for `table`: "-" hands positional arguments back
 * in place (glibc's RETURN_IN_ORDER, which POSIXLY_CORRECT does not turn
 * off), ":" tells a missing value (':') from an unknown option ('?'). */
static void build_shorts(const struct option *table, char *shorts, size_t size)
{
    size_t n = 0;
    shorts[n++] = '-';
    shorts[n++] = ':';
    for (const struct option *t = table; t->name; t++)
        if (t->val > 0 && t->val < CLI_OPT_MAX_MEMORY && n + 3 < size) {
            shorts[n++] = (char)t->val;
            if (t->has_arg == required_argument)
                shorts[n++] = ':';
        }
    shorts[n] = 0;
}

/* The entry of long option `arg` ("--fr", "--frames=3"): the one it names
 * exactly, else the one it abbreviates; NULL when none or several do
 * (*matches tells which). */
static const struct option *long_entry(const struct option *table, const char *arg, int *matches)
{
    const char *name = arg + 2;
    size_t len = strcspn(name, "=");
    const struct option *found = NULL;
    *matches = 0;
    for (const struct option *t = table; t->name; t++) {
        if (strncmp(t->name, name, len) != 0)
            continue;
        if (strlen(t->name) == len) {
            *matches = 1;
            return t;
        }
        found = ++*matches == 1 ? t : NULL;
    }
    return found;
}

/* The usage error of a '?' or ':' from getopt_long on argument `arg`. */
static int bad_option(const cli_options_t *o, int c, const char *arg)
{
    int is_long = strncmp(arg, "--", 2) == 0, matches = 0;
    const struct option *t = is_long ? long_entry(o->table, arg, &matches) : NULL;
    if (c == ':')
        return is_long && t ? cli_usage_error("--%s needs a value", t->name)
                            : cli_usage_error("-%c needs a value", optopt);
    if (is_long && t && optopt)
        return cli_usage_error("--%s takes no value", t->name);
    if (is_long && matches > 1) {
        char names[512] = "";
        size_t used = 0, len = strcspn(arg + 2, "=");
        for (const struct option *e = o->table; e->name && used < sizeof names; e++)
            if (strncmp(e->name, arg + 2, len) == 0)
                used += (size_t)snprintf(names + used, sizeof names - used, "%s--%s", used ? ", " : "", e->name);
        return cli_usage_error("option '%.*s' is ambiguous (%s)", (int)len + 2, arg, names);
    }
    return cli_usage_error("unknown option '%s'", arg);
}

int cli_next_option(cli_options_t *o)
{
    if (!o->started) {
        build_shorts(o->table, o->shorts, sizeof o->shorts);
        opterr = 0;
        optind = 0; /* glibc: start a new scan (a dispatcher's command may have parsed before) */
        o->started = 1;
    }
    o->value = NULL;
    o->name[0] = 0;
    if (o->rest) { /* after "--" */
        if (o->rest >= o->argc)
            return -1;
        o->value = o->argv[o->rest++];
        return CLI_ARGUMENT;
    }
    /* Arguments stay in place, so the one getopt reads is argv[optind]
     * (optind stays on a group of short options "-qf" until its end). */
    int at = optind ? optind : 1, index = -1;
    const char *arg = at < o->argc ? o->argv[at] : "";
    int c = getopt_long(o->argc, o->argv, o->shorts, o->table, &index);
    if (c == -1) {
        o->rest = optind < o->argc ? optind : o->argc;
        return cli_next_option(o);
    }
    if (c == 1) {
        o->value = optarg;
        return CLI_ARGUMENT;
    }
    if (c == '?' || c == ':') {
        bad_option(o, c, arg);
        return CLI_BAD_OPTION;
    }
    o->value = optarg;
    if (index >= 0)
        snprintf(o->name, sizeof o->name, "--%s", o->table[index].name);
    else
        snprintf(o->name, sizeof o->name, "-%c", c);
    return c;
}
