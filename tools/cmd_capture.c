/* cmd_capture.c — `pseq capture SUBCOMMAND`: the capture-side commands
 * (simulate a rig, record a camera host's stream). Each lives in its own
 * file; this only dispatches. */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "cmd_capture.h"

struct subcommand {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
};

static const struct subcommand subcommands[] = {
    /* simulate (tools/cmd_capture_simulate.c) */
    { "simulate", cmd_capture_simulate, "simulate the rig moving through a synthetic scene" },

    /* record (tools/cmd_capture_record.c) */
    { "record", cmd_capture_record, "record a camera host's raw stream into a container" },

    { NULL, NULL, NULL }
};

static void print_usage(FILE *out)
{
    fprintf(out, "usage: pseq capture SUBCOMMAND [ARGS]\n\nSubcommands:\n");
    for (const struct subcommand *s = subcommands; s->name; s++)
        fprintf(out, "  %-10s %s\n", s->name, s->summary);
}

int cmd_capture(int argc, char **argv)
{
    if (argc < 2 || cli_is_help(argv[1])) {
        print_usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? CLI_USAGE : CLI_OK;
    }
    for (const struct subcommand *s = subcommands; s->name; s++)
        if (strcmp(s->name, argv[1]) == 0) {
            static char name[64];
            snprintf(name, sizeof name, "capture %s", s->name);
            cli_command = name;
            return s->run(argc - 1, argv + 1);
        }
    return cli_usage_error("'%s' is not a capture subcommand", argv[1]);
}
