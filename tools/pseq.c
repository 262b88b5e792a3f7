/* pseq.c — the front end: `pseq COMMAND [ARGS]`, in the manner of git.
 * Commands are listed in commands.h; each lives in its own cmd_*.c file. */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "pseq.h"
#include "signals.h"

struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
};

static const struct command commands[] = {
#define PSEQ_COMMAND(name, fn, summary) { name, fn, summary },
#include "commands.h"
#undef PSEQ_COMMAND
};

static void print_help(FILE *out)
{
    fprintf(out,
            "usage: pseq COMMAND [ARGS]\n"
            "       pseq COMMAND --help\n"
            "       pseq --version\n\n"
            "Spatially varying image based lighting from light probe sequences.\n\n"
            "Commands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(out, "  %-10s %s\n", commands[i].name, commands[i].summary);
    fprintf(out, "\nThe container format is specified in spec/format.md.\n");
}

static int dispatch(int argc, char **argv)
{
    if (argc < 2) {
        print_help(stderr);
        return CLI_USAGE;
    }
    const char *name = argv[1];
    if (strcmp(name, "--version") == 0 || strcmp(name, "version") == 0) {
        printf("%s\n", pseq_version_string());
        return CLI_OK;
    }
    if (strcmp(name, "help") == 0 || cli_is_help(name)) {
        if (argc > 2 && strcmp(name, "help") == 0) {
            for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
                if (strcmp(commands[i].name, argv[2]) == 0) {
                    char *args[] = { argv[2], "--help", NULL };
                    cli_command = commands[i].name;
                    return commands[i].run(2, args);
                }
            fprintf(stderr, "pseq: '%s' is not a command; see 'pseq help'\n", argv[2]);
            return CLI_USAGE;
        }
        print_help(stdout);
        return CLI_OK;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(commands[i].name, name) == 0) {
            cli_command = commands[i].name;
            signals_install();
            return commands[i].run(argc - 1, argv + 1);
        }
    fprintf(stderr, "pseq: '%s' is not a command; see 'pseq help'\n", name);
    return CLI_USAGE;
}

/* What a command prints on stdout is buffered: a full disk or a broken
 * device shows only at the flush. A command whose output was lost fails,
 * naming the reason (a JSON report cut short is worse than none). */
static int finish_stdout(int rc)
{
    errno = 0;
    int failed = fflush(stdout) != 0 || ferror(stdout);
    int e = errno;
    if (fclose(stdout) != 0 && !failed) {
        failed = 1;
        e = errno;
    }
    if (!failed)
        return rc;
    cli_error("standard output: %s", strerror(e ? e : EIO));
    return rc ? rc : CLI_FAILED;
}

int main(int argc, char **argv)
{
    return finish_stdout(dispatch(argc, argv));
}
