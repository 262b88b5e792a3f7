/* light_tables.h — pseq convert --light-tables (light_tables.c). */
#ifndef PSEQ_TOOLS_LIGHT_TABLES_H
#define PSEQ_TOOLS_LIGHT_TABLES_H

#include <stdint.h>

/* Write OUT: every record of IN but its stale light-tables records and
 * those replaced, then the light-tables records of SCENE's lights (one per
 * distinct light over its frames; its light's volume must be IN's) or,
 * without SCENE, of the default light of IN's volume, and with `tool` a
 * provenance record of argv ("pseq" + argv). flags: PSEQ_WRITE_OVERWRITE.
 * OUT may be IN (written aside, renamed over it once complete). Returns a
 * CLI_* code, errors printed. */
int light_tables_convert(const char *in, const char *out, const char *scene, uint32_t flags, int quiet,
                         const char *tool, int argc, char **argv);

#endif /* PSEQ_TOOLS_LIGHT_TABLES_H */
