/* cmd_recover.c — `pseq recover IN OUT`: write a valid container holding
 * every intact record of IN, and report what was dropped. IN is only read. */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "pseq.h"

static const char usage[] =
    "usage: pseq recover [--force] IN OUT\n"
    "\n"
    "Rebuild a container whose writer died (a .partial file) or that is damaged:\n"
    "every intact record of IN is copied to OUT, in order, with a new index and\n"
    "footer; damaged and incomplete records are listed and left out. IN is never\n"
    "modified; OUT appears only when complete.\n"
    "\n"
    "  --force   replace OUT if it exists, and remove a stale OUT.partial\n"
    "            (one no running process holds: left by a killed run)\n";

/* Problems are printed one behind: the last may be why recovery failed
 * (the output's disk, a file that is not a container), and then it goes
 * into the one failure line instead of a line of its own. */
struct problems {
    const char *in;
    char last[600];
    int pending;
};

static void print_pending(struct problems *pr)
{
    if (pr->pending)
        fprintf(stderr, "pseq recover: %s: %s\n", pr->in, pr->last);
    pr->pending = 0;
}

static void print_dropped(void *user, const pseq_problem_t *p)
{
    struct problems *pr = user;
    print_pending(pr);
    snprintf(pr->last, sizeof pr->last, "offset %llu: %s", (unsigned long long)p->offset, p->message);
    pr->pending = 1;
}

int cmd_recover(int argc, char **argv)
{
    enum { OPT_FORCE = CLI_OPT_COMMAND };
    static const struct option table[] = { CLI_OPTION_HELP, { "force", no_argument, NULL, OPT_FORCE },
                                           CLI_OPTIONS_END };
    cli_options_t args = CLI_OPTIONS(argc, argv, table);
    const char *in = NULL, *out = NULL;
    int force = 0, c;
    while ((c = cli_next_option(&args)) != -1) {
        if (c == 'h') {
            fputs(usage, stdout);
            return CLI_OK;
        } else if (c == OPT_FORCE) {
            force = 1;
        } else if (c != CLI_ARGUMENT) {
            return CLI_USAGE;
        } else if (!in) {
            in = args.value;
        } else if (!out) {
            out = args.value;
        } else {
            return cli_usage_error("too many arguments");
        }
    }
    if (!in || !out)
        return cli_usage_error("IN and OUT are both needed");
    int distinct = cli_check_distinct(in, out);
    if (distinct != CLI_OK)
        return distinct;
    if (cli_check_partial(out, force, CLI_STALE_DERIVED) != CLI_OK || cli_check_output(out, force))
        return CLI_FAILED;
    pseq_writer_options_t opt = PSEQ_WRITER_OPTIONS;
    if (force)
        opt.flags |= PSEQ_WRITE_OVERWRITE;
    pseq_recover_report_t rep;
    struct problems pr = { .in = in };
    pseq_result_t rc = pseq_recover(in, out, NULL, &opt, print_dropped, &pr, &rep);
    if (rc) {
        if (pr.pending)
            cli_error("%s: nothing written to %s: %s", in, out, pr.last);
        else
            cli_error("%s: nothing written to %s (%s)", in, out, pseq_strerror(rc));
        return CLI_FAILED;
    }
    print_pending(&pr);
    printf("%s: kept %llu records, dropped %llu (%llu of %llu bytes not carried over)\n", out,
           (unsigned long long)rep.kept, (unsigned long long)rep.dropped, (unsigned long long)rep.dropped_bytes,
           (unsigned long long)rep.input_bytes);
    return CLI_OK;
}
