/* cmd_export.c — `pseq export exr|vdb|lights ...`: hand a container's probes to
 * other tools (README, "pseq export"). */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "cmd_export.h"

static const char usage[] =
    "usage: pseq export exr FILE -o OUTPUT [options]   probes as OpenEXR images\n"
    "       pseq export vdb FILE -o OUTPUT [options]   the probe volume, or a lighting volume, as OpenVDB\n"
    "       pseq export lights FILE -o OUT.json [--world W.exr]   compact sources as point lights, far field\n"
    "\n"
    "'pseq export exr --help', 'pseq export vdb --help' and 'pseq export lights --help' list the options.\n";

void cmd_export_progress(void *user, uint64_t done, uint64_t total)
{
    cli_progress(user, done, total);
    if (done == total)
        cli_progress_done();
}

int cmd_export(int argc, char **argv)
{
    if (argc < 2 || cli_is_help(argv[1])) {
        fputs(usage, argc < 2 ? stderr : stdout);
        return argc < 2 ? CLI_USAGE : CLI_OK;
    }
    if (strcmp(argv[1], "exr") == 0) {
        cli_command = "export exr";
        return cmd_export_exr(argc - 1, argv + 1);
    }
    if (strcmp(argv[1], "vdb") == 0) {
        cli_command = "export vdb";
        return cmd_export_vdb(argc - 1, argv + 1);
    }
    if (strcmp(argv[1], "lights") == 0) {
        cli_command = "export lights";
        return cmd_export_lights(argc - 1, argv + 1);
    }
    return cli_usage_error("unknown format '%s' (exr, vdb or lights)", argv[1]);
}
