/* cli.h — what every pseq subcommand shares: one error voice, exit codes,
 * and small parsing helpers. Errors are one line on stderr:
 *   pseq <command>: <file>: <problem>
 */
#ifndef PSEQ_CLI_H
#define PSEQ_CLI_H

#include <getopt.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include "pseq.h"

/* Exit codes of every subcommand. */
enum {
    CLI_OK = 0,      /* done */
    CLI_FAILED = 1,  /* bad data, failed I/O, or a check that found problems */
    CLI_USAGE = 2    /* wrong arguments */
};

/* Name of the running subcommand ("info"), set by the dispatcher. */
extern const char *cli_command;

/* Print "pseq <command>: <formatted>" and a newline on stderr. */
void cli_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* Print a note on stderr in the same voice (warnings, progress summaries). */
void cli_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* Usage error: the message, then "try 'pseq <command> --help'"; returns CLI_USAGE. */
int cli_usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Report a libpseq failure on `path`, preferring the handle's message. Returns CLI_FAILED. */
int cli_fail(const char *path, pseq_result_t code, const char *message);

/* Before any work: can `path` be written as an output? Its folder must
 * exist and be writable, `path` must not be a folder, and an existing file
 * is refused unless `replace` (the command's --force, or a command whose
 * outputs are always replaced). Returns 0, or CLI_FAILED after one
 * cli_error line naming `path` and the reason. Nothing is created. */
int cli_check_output(const char *path, int replace);

/* Strict number parsing: the whole string must be a number in range.
 * Return 0 on success, -1 (after cli_error naming `what`) otherwise. */
int cli_parse_int(const char *text, const char *what, long long min, long long max, long long *out);
int cli_parse_double(const char *text, const char *what, double min, double max, double *out);

/* A size "WxH", each side a whole number in [min, max]. Returns 0, or -1
 * after cli_error naming `what`. */
int cli_parse_size(const char *text, const char *what, uint32_t min, uint32_t max, uint32_t *w, uint32_t *h);

/* The command line as "pseq ARG ..." (argv[0] is the subcommand), for
 * provenance records; malloc'ed, NULL when out of memory. */
char *cli_command_line(int argc, char **argv);

/* Inputs are never modified: refuse (one line naming both, CLI_USAGE) when
 * the output `out` is the input `in` — the same file by device and inode,
 * whatever the spelling ("X", "./X", a symlink, a hard link) — or when `out`'s
 * temporary "<out>.partial" is. Returns CLI_OK when they are different files
 * (or `in` cannot be read: its reader reports that). */
int cli_check_distinct(const char *in, const char *out);

/* The same for every pair of `ins` and `outs` (NULL entries are skipped):
 * the first refusal's status, or CLI_OK. */
int cli_check_distinct_all(const char *const *ins, size_t n_ins, const char *const *outs, size_t n_outs);

/* Before writing the container `out`: its temporary "<out>.partial", if
 * there, is either held by a running writer (its lock, pseq_temp.h:
 * refused) or stale, left by a run that was killed. A command that derives
 * its output from inputs that are still there (CLI_STALE_DERIVED) removes a
 * stale one under `force` and says so in one line, and refuses without;
 * capture record (CLI_STALE_KEEP) never removes one — after kill -9 it holds
 * the only copy of the frames — and names the pseq recover command to run.
 * Returns CLI_OK, or CLI_FAILED after one line. */
enum { CLI_STALE_DERIVED, CLI_STALE_KEEP };
int cli_check_partial(const char *out, int force, int policy);

/* EXR, VDB and PNG writers write "<out>.tmp-<pid>" (or "<out>.tmp-<pid><ext>",
 * pseq_output.h) and rename it; one that was killed leaves it behind. Such files never
 * block a run (another pid, another name), and an unfinished image is worth
 * nothing: remove those of `out` whose process is gone, one line each. */
void cli_remove_stale_temps(const char *out);

/* True when `arg` is "-h" or "--help" (the dispatchers' first argument). */
int cli_is_help(const char *arg);

/* ---- Options ----
 * Every command parses its options with getopt_long, through one table of
 * `struct option` ending with CLI_OPTIONS_END. An entry whose `val` is a
 * character is also that short option (CLI_OPTION_HELP: -h and --help);
 * long-only entries number from CLI_OPT_COMMAND (the ids below it are the
 * shared ones of cli.h). getopt_long accepts "--name value", "--name=value",
 * "-x value", "-xvalue" and unambiguous abbreviations ("--fr" for
 * "--frames"); a value is the next argument whatever it starts with, so
 * "--z -1:2" works. */
enum {
    CLI_OPT_MAX_MEMORY = 256, /* CLI_LIMITS_OPTIONS */
    CLI_OPT_YES,
    CLI_OPT_COMMAND = 272 /* a command's own long-only options start here */
};
#define CLI_OPTION_HELP { "help", no_argument, NULL, 'h' }
#define CLI_OPTIONS_END { NULL, 0, NULL, 0 }

/* One walk over argv[1 .. argc-1] (argv[0] is the command). */
typedef struct cli_options {
    int argc;
    char **argv;
    const struct option *table;
    const char *value; /* the option's value, or the positional argument */
    char name[64];     /* the option as messages name it: "--frames", "-o" */
    char shorts[96];   /* getopt's option string, built from the table */
    int started, rest; /* rest: after "--", the next argument to hand out */
} cli_options_t;
#define CLI_OPTIONS(argc, argv, table) { (argc), (argv), (table), NULL, "", "", 0, 0 }

enum { CLI_ARGUMENT = 1, CLI_BAD_OPTION = '?' };

/* The next item of the command line, in the order given (positional
 * arguments are not moved behind the options, whatever POSIXLY_CORRECT
 * says, so "one FILE only" and the like come where they always did):
 * an option's `val` (its value in o->value, its name in o->name);
 * CLI_ARGUMENT for a positional argument (in o->value; "-" is one, and so
 * is everything after "--"); -1 at the end; or CLI_BAD_OPTION after the
 * usage error (cli_usage_error: "unknown option '--bogus'", "--size needs
 * a value", "--json takes no value", an ambiguous abbreviation): the
 * caller returns CLI_USAGE. */
int cli_next_option(cli_options_t *o);

/* Progress on a terminal (stderr is a tty and not quiet): a single line
 * redrawn in place. cli_progress_done ends it. Silent otherwise. */
void cli_progress(const char *label, uint64_t done, uint64_t total);
void cli_progress_done(void);

/* ---- Pre-flight limits ----
 * Every command with an option that sets a size estimates what the request
 * needs (its library's estimator fills a pseq_estimate_t) and checks it here
 * before any work: memory against --max-memory (default: three quarters of
 * the physical memory), the output against the free space of its folder.
 * --yes goes on past both. */
typedef struct cli_limits {
    double max_memory_bytes; /* 0: the default */
    int yes;                 /* --yes: go on whatever the estimate */
} cli_limits_t;

/* The usage lines of the two options, for --help texts. */
#define CLI_LIMITS_USAGE                                                                                   \
    "  --max-memory SIZE   refuse requests estimated to need more memory (SIZE in\n"                       \
    "                      bytes, or with k, M, G, T; default: 3/4 of physical memory)\n"                  \
    "  --yes               go on even past the memory limit or the free disk space\n"

/* The two options' entries, for a command's option table. */
#define CLI_LIMITS_OPTIONS                                                                                 \
    { "max-memory", required_argument, NULL, CLI_OPT_MAX_MEMORY }, { "yes", no_argument, NULL, CLI_OPT_YES }

/* When `option` (cli_next_option's) is --max-memory SIZE or --yes: record
 * it and return 1; -1 (after cli_error) for a bad SIZE; 0 for any other. */
int cli_limits_option(int option, const char *value, cli_limits_t *limits);

/* The check, as a pseq_preflight_fn (`user` is a const cli_limits_t *):
 * 0, or non-zero with one line in `why`, e.g.
 * "needs 193 GB for out.pseq; 78 GB free on /work (--yes to try anyway)". */
int cli_preflight_check(void *user, const pseq_estimate_t *estimate, char *why, size_t why_size);

/* cli_preflight_check for a command that estimates by itself: CLI_OK, or
 * CLI_FAILED after printing the line. */
int cli_preflight(const cli_limits_t *limits, const pseq_estimate_t *estimate);

/* Every subcommand's entry point, from the table. */
#define PSEQ_COMMAND(name, fn, summary) int fn(int argc, char **argv);
#include "commands.h"
#undef PSEQ_COMMAND

#endif /* PSEQ_CLI_H */
