/* cmd_export_vdb.c — `pseq export vdb`: placeholder until the VDB writer lands (in progress). */
#include "cli.h"
#include "cmd_export.h"

int cmd_export_vdb(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    cli_error("not yet");
    return CLI_FAILED;
}
