/* cli.c — the shared voice of the pseq subcommands (see cli.h). */
#include "cli.h"
#include "pseq_temp.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

const char *cli_command = "pseq";

static void vreport(const char *fmt, va_list ap)
{
    fprintf(stderr, "pseq %s: ", cli_command);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
}

void cli_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vreport(fmt, ap);
    va_end(ap);
}

void cli_warn(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vreport(fmt, ap);
    va_end(ap);
}

int cli_usage_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vreport(fmt, ap);
    va_end(ap);
    fprintf(stderr, "try 'pseq %s --help'\n", cli_command);
    return CLI_USAGE;
}

int cli_fail(const char *path, pseq_result_t code, const char *message)
{
    if (message && *message)
        cli_error("%s: %s", path, message);
    else
        cli_error("%s: %s", path, pseq_strerror(code));
    return CLI_FAILED;
}

/* The folder `path` is written in: what is left of the last '/' ("."
 * without one, "/" for "/x"). Non-zero when it does not fit in `size`. */
static int folder_of(const char *path, char *dir, size_t size)
{
    const char *slash = strrchr(path, '/');
    int n;
    if (!slash)
        n = snprintf(dir, size, ".");
    else if (slash == path)
        n = snprintf(dir, size, "/");
    else
        n = snprintf(dir, size, "%.*s", (int)(slash - path), path);
    return n < 0 || (size_t)n >= size;
}

int cli_check_output(const char *path, int replace)
{
    struct stat st;
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode)) {
            cli_error("%s: is a folder, not a file", path);
            return CLI_FAILED;
        }
        if (!replace) {
            cli_error("%s exists (not overwriting it)", path);
            return CLI_FAILED;
        }
    }
    char dir[4096];
    if (folder_of(path, dir, sizeof dir)) {
        cli_error("%s: path too long", path);
        return CLI_FAILED;
    }
    int e = stat(dir, &st) != 0 ? errno : S_ISDIR(st.st_mode) ? 0 : ENOTDIR;
    if (e) {
        cli_error("%s: %s", path, strerror(e));
        return CLI_FAILED;
    }
    if (access(dir, W_OK | X_OK) != 0) {
        cli_error("%s: cannot write in %s: %s", path, dir, strerror(errno));
        return CLI_FAILED;
    }
    return 0;
}

int cli_parse_int(const char *text, const char *what, long long min, long long max, long long *out)
{
    char *end = NULL;
    errno = 0;
    long long v = strtoll(text, &end, 0);
    if (errno || end == text || *end || v < min || v > max) {
        cli_error("%s: '%s' is not a whole number from %lld to %lld", what, text, min, max);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_parse_double(const char *text, const char *what, double min, double max, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (errno || end == text || *end || !isfinite(v) || v < min || v > max) {
        cli_error("%s: '%s' is not a number from %g to %g", what, text, min, max);
        return -1;
    }
    *out = v;
    return 0;
}

/* A whole number in [min, max] spanning exactly [text, end). */
static int parse_side(const char *text, const char *end, uint32_t min, uint32_t max, uint32_t *out)
{
    char *stop = NULL;
    errno = 0;
    long long v = end > text && (*text >= '0' && *text <= '9') ? strtoll(text, &stop, 10) : -1;
    if (errno || stop != end || v < min || v > max)
        return -1;
    *out = (uint32_t)v;
    return 0;
}

int cli_parse_size(const char *text, const char *what, uint32_t min, uint32_t max, uint32_t *w, uint32_t *h)
{
    const char *x = strchr(text, 'x');
    if (!x || parse_side(text, x, min, max, w) || parse_side(x + 1, x + 1 + strlen(x + 1), min, max, h)) {
        cli_error("%s: '%s' is not a size WxH with sides %u to %u", what, text, min, max);
        return -1;
    }
    return 0;
}

char *cli_command_line(int argc, char **argv)
{
    size_t n = strlen("pseq") + 1;
    for (int i = 0; i < argc; i++)
        n += strlen(argv[i]) + 1;
    char *s = malloc(n);
    if (!s)
        return NULL;
    char *at = s + sprintf(s, "pseq");
    for (int i = 0; i < argc; i++)
        at += sprintf(at, " %s", argv[i]);
    return s;
}

/* stat() follows symbolic links, so each name resolves to the file itself. */
static int is_file(const struct stat *in, const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && st.st_dev == in->st_dev && st.st_ino == in->st_ino;
}

int cli_check_distinct(const char *in, const char *out)
{
    struct stat st;
    if (!in || !out || strcmp(in, "-") == 0 || stat(in, &st) != 0)
        return CLI_OK;
    if (is_file(&st, out)) {
        cli_error("%s: is the input %s (the same file); inputs are never modified: write to another name", out, in);
        return CLI_USAGE;
    }
    char partial[4096];
    if (snprintf(partial, sizeof partial, "%s.partial", out) < (int)sizeof partial && is_file(&st, partial)) {
        cli_error("%s: its temporary %s is the input; write to another name", out, partial);
        return CLI_USAGE;
    }
    return CLI_OK;
}

int cli_check_distinct_all(const char *const *ins, size_t n_ins, const char *const *outs, size_t n_outs)
{
    for (size_t o = 0; o < n_outs; o++)
        for (size_t i = 0; i < n_ins; i++) {
            int rc = outs[o] ? cli_check_distinct(ins[i], outs[o]) : CLI_OK;
            if (rc != CLI_OK)
                return rc;
        }
    return CLI_OK;
}

int cli_check_partial(const char *out, int force, int policy)
{
    char partial[4096];
    if (!out || snprintf(partial, sizeof partial, "%s.partial", out) >= (int)sizeof partial)
        return CLI_OK; /* the writer reports a name too long */
    int state = pseq_temp_state(partial, 0);
    if (state == PSEQ_TEMP_ABSENT)
        return CLI_OK;
    if (state < 0) {
        cli_error("%s: cannot tell whether a running process is writing it: %s", partial, strerror(errno));
        return CLI_FAILED;
    }
    if (state == PSEQ_TEMP_LIVE) {
        cli_error("%s: being written by a running process (it holds the file's lock); not touching it", partial);
        return CLI_FAILED;
    }
    if (policy == CLI_STALE_KEEP) {
        size_t n = strlen(out);
        int ext = n > 5 && strcmp(out + n - 5, ".pseq") == 0;
        cli_error("%s: left by a recording that was killed; it may hold the only copy of its frames: run "
                  "'pseq recover %s %.*s-recovered%s', then remove it",
                  partial, partial, (int)(ext ? n - 5 : n), out, ext ? ".pseq" : "");
        return CLI_FAILED;
    }
    if (!force) {
        cli_error("%s: left by an interrupted run (no process holds it); --force removes it", partial);
        return CLI_FAILED;
    }
    state = pseq_temp_state(partial, 1);
    if (state == PSEQ_TEMP_LIVE || state < 0) {
        cli_error("%s: %s", partial, state < 0 ? strerror(errno) : "a running process took it; not touching it");
        return CLI_FAILED;
    }
    if (state == PSEQ_TEMP_STALE)
        cli_warn("%s: removed, a stale temporary left by an interrupted run", partial);
    return CLI_OK;
}

/* The pid in `entry` if it is prefix ".tmp-" digits suffix, else 0. */
static long temp_pid(const char *entry, const char *prefix, size_t prefix_len, const char *suffix)
{
    if (strncmp(entry, prefix, prefix_len) != 0 || strncmp(entry + prefix_len, ".tmp-", 5) != 0)
        return 0;
    char *end;
    const char *digits = entry + prefix_len + 5;
    if (*digits < '1' || *digits > '9')
        return 0;
    errno = 0;
    long pid = strtol(digits, &end, 10);
    return errno || strcmp(end, suffix) != 0 ? 0 : pid;
}

void cli_remove_stale_temps(const char *out)
{
    char dir[4096]; /* with its trailing slash; "" for the current folder */
    const char *slash = strrchr(out, '/'), *base = slash ? slash + 1 : out;
    if (snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - out) + 1 : 0, out) >= (int)sizeof dir)
        return;
    /* The names pseq_output.h gives: OUT.tmp-PID, or OUT.tmp-PID.EXT where a
     * library picks the format by the extension. */
    const char *dot = strrchr(base, '.');
    size_t base_len = strlen(base);
    DIR *d = opendir(dir[0] ? dir : ".");
    if (!d)
        return; /* the writer reports an unusable folder */
    struct dirent *e;
    while ((e = readdir(d))) {
        long pid = temp_pid(e->d_name, base, base_len, "");
        if (!pid && dot && dot != base)
            pid = temp_pid(e->d_name, base, base_len, dot);
        /* Gone: no such process. A live one (or one not ours to signal) keeps its file. */
        if (!pid || pid == (long)getpid() || kill((pid_t)pid, 0) == 0 || errno != ESRCH)
            continue;
        char path[8192];
        snprintf(path, sizeof path, "%s%s", dir, e->d_name);
        if (unlink(path) == 0)
            cli_warn("%s: removed, a stale temporary left by a killed run (process %ld)", path, pid);
    }
    closedir(d);
}

int cli_is_help(const char *arg)
{
    return strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0;
}

static int progress_shown;

void cli_progress(const char *label, uint64_t done, uint64_t total)
{
    if (!isatty(STDERR_FILENO) || getenv("PSEQ_QUIET"))
        return;
    int width = 30;
    int filled = total ? (int)(width * (double)done / (double)total) : 0;
    if (filled > width)
        filled = width;
    fprintf(stderr, "\r%s [%.*s%*s] %llu/%llu", label, filled, "##############################",
            width - filled, "", (unsigned long long)done, (unsigned long long)total);
    fflush(stderr);
    progress_shown = 1;
}

void cli_progress_done(void)
{
    if (progress_shown) {
        fputc('\n', stderr);
        progress_shown = 0;
    }
}

/* ---- Pre-flight limits (cli.h) ---- */

static double physical_memory_bytes(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    return pages > 0 && page > 0 ? (double)pages * (double)page : 0;
}

/* "193 GB", "1.5 GB", "640 MB": decimal units, as df -H and disk labels. */
static const char *format_bytes(double bytes, char buf[32])
{
    static const char *const unit[] = { "bytes", "kB", "MB", "GB", "TB", "PB", "EB" };
    int u = 0;
    while (bytes >= 1000 && u < 6)
        bytes /= 1000, u++;
    snprintf(buf, 32, u == 0 || bytes >= 10 ? "%.0f %s" : "%.1f %s", bytes, unit[u]);
    return buf;
}

int cli_limits_option(int option, const char *v, cli_limits_t *limits)
{
    if (option == CLI_OPT_YES) {
        limits->yes = 1;
        return 1;
    }
    if (option != CLI_OPT_MAX_MEMORY)
        return 0;
    char *end = NULL;
    errno = 0;
    double x = v ? strtod(v, &end) : -1;
    double scale = 1;
    if (v && end != v) {
        const char *units = "kMGT";
        const char *u = *end ? strchr(units, *end == 'K' ? 'k' : *end) : NULL;
        if (u) {
            scale = pow(1000, (double)(u - units + 1));
            end++;
        }
    }
    if (!v || errno || end == v || *end || !isfinite(x) || !(x > 0) || !isfinite(x * scale)) {
        cli_error("--max-memory: '%s' is not a size in bytes (a number, optionally with k, M, G or T)",
                  v ? v : "");
        return -1;
    }
    limits->max_memory_bytes = x * scale;
    return 1;
}

int cli_preflight_check(void *user, const pseq_estimate_t *e, char *why, size_t why_size)
{
    const cli_limits_t *l = user;
    char need[32], have[32];
    if (l && l->yes)
        return 0;
    double ram = physical_memory_bytes();
    double limit = l && l->max_memory_bytes > 0 ? l->max_memory_bytes : 0.75 * ram;
    if (limit > 0 && e->memory_bytes > limit) {
        char rambuf[32], source[64] = "--max-memory";
        if (!(l && l->max_memory_bytes > 0))
            snprintf(source, sizeof source, "3/4 of %s of RAM", format_bytes(ram, rambuf));
        snprintf(why, why_size, "needs %s of memory; the limit is %s (%s; --max-memory SIZE or --yes to go on)",
                 format_bytes(e->memory_bytes, need), format_bytes(limit, have), source);
        return 1;
    }
    if (e->output && e->output_bytes > 0) {
        char dir[4096];
        struct statvfs fs;
        /* An unreadable folder is for the writer to report, naming it. */
        if (!folder_of(e->output, dir, sizeof dir) && statvfs(dir, &fs) == 0) {
            double free_bytes = (double)fs.f_bavail * (double)fs.f_frsize;
            if (e->output_bytes > free_bytes) {
                snprintf(why, why_size, "needs %s for %s; %s free on %s (--yes to try anyway)",
                         format_bytes(e->output_bytes, need), e->output, format_bytes(free_bytes, have), dir);
                return 1;
            }
        }
    }
    return 0;
}

int cli_preflight(const cli_limits_t *limits, const pseq_estimate_t *estimate)
{
    char why[512];
    if (!cli_preflight_check((void *)limits, estimate, why, sizeof why))
        return CLI_OK;
    cli_error("%s", why);
    return CLI_FAILED;
}
