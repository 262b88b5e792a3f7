/* cmd_verify.c — `pseq verify FILE`: check every checksum and structural
 * rule (spec/format.md §11); list the offset and kind of each problem. */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "pseq.h"

static const char usage[] =
    "usage: pseq verify [-q] FILE\n"
    "\n"
    "Check every byte of a container: the file header, each record's header and\n"
    "payload checksums, decoding, each record's typed layout and values, that each\n"
    "sphere-view probe has its camera's calibration (of its size, with a sphere)\n"
    "in force at its frame, the index against the records, and the footer.\n"
    "Exits 0 when the file is clean; otherwise lists\n"
    "each problem as 'OFFSET KIND: what is wrong' and exits 1.\n"
    "\n"
    "  -q, --quiet   print nothing; the exit status tells\n";

struct listing {
    const char *path;
    int quiet;
};

static void print_problem(void *user, const pseq_problem_t *p)
{
    const struct listing *l = user;
    if (l->quiet)
        return;
    const char *kind = p->kind ? pseq_kind_name(p->kind) : NULL;
    printf("%s: offset %llu %s: %s [%s]\n", l->path, (unsigned long long)p->offset, kind ? kind : "-", p->message,
           pseq_strerror(p->code));
}

int cmd_verify(int argc, char **argv)
{
    static const struct option table[] = { CLI_OPTION_HELP, { "quiet", no_argument, NULL, 'q' }, CLI_OPTIONS_END };
    cli_options_t args = CLI_OPTIONS(argc, argv, table);
    const char *path = NULL;
    int quiet = 0, c;
    while ((c = cli_next_option(&args)) != -1) {
        if (c == 'h') {
            fputs(usage, stdout);
            return CLI_OK;
        } else if (c == 'q') {
            quiet = 1;
        } else if (c != CLI_ARGUMENT) {
            return CLI_USAGE;
        } else if (path) {
            return cli_usage_error("one FILE only");
        } else {
            path = args.value;
        }
    }
    if (!path)
        return cli_usage_error("no FILE given");
    struct listing l = { path, quiet };
    pseq_verify_report_t rep;
    pseq_result_t rc = pseq_verify(path, NULL, print_problem, &l, &rep);
    if (rc) {
        if (!quiet)
            cli_error("%s: %llu problem(s), %llu bad record(s), %llu intact", path, (unsigned long long)rep.problems,
                      (unsigned long long)rep.bad_records, (unsigned long long)rep.records);
        return CLI_FAILED;
    }
    if (!quiet)
        printf("%s: ok, %llu records%s\n", path, (unsigned long long)rep.records,
               rep.unknown_kinds ? " (some of kinds this version does not know, skipped)" : "");
    return CLI_OK;
}
