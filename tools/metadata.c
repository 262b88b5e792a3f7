/* metadata.c — see metadata.h. */
#include "metadata.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "libformat/util/utc_time.h"

int metadata_session_arg(metadata_session_t *s, const char *text)
{
    const char *eq = strchr(text, '=');
    if (!eq || eq == text)
        return cli_usage_error("--session: '%s' is not KEY=VALUE", text);
    if (s->count == METADATA_MAX_SESSION)
        return cli_usage_error("--session: more than %d entries", METADATA_MAX_SESSION);
    char *key = strndup(text, (size_t)(eq - text));
    if (!key)
        return CLI_FAILED;
    s->items[s->count++] = (pseq_kv_t){ key, eq + 1 };
    return CLI_OK;
}

void metadata_free(metadata_session_t *s)
{
    for (size_t i = 0; i < s->count; i++)
        free((char *)s->items[i].key);
    s->count = 0;
}

pseq_result_t metadata_write_session(pseq_writer_t *w, const pseq_kv_t *defaults, size_t default_count,
                                     const metadata_session_t *user)
{
    pseq_kv_t all[METADATA_MAX_SESSION * 2];
    size_t n = 0;
    for (size_t d = 0; d < default_count && n < METADATA_MAX_SESSION; d++) {
        int given = 0;
        for (size_t i = 0; i < user->count; i++)
            given |= strcmp(user->items[i].key, defaults[d].key) == 0;
        if (!given)
            all[n++] = defaults[d];
    }
    for (size_t i = 0; i < user->count; i++)
        all[n++] = user->items[i];
    return pseq_write_session(w, all, n);
}

pseq_result_t metadata_write_provenance(pseq_writer_t *w, const char *tool, const char *command_prefix, int argc,
                                        char **argv, const char *inputs)
{
    return metadata_write_provenance_digests(w, tool, command_prefix, argc, argv, inputs, NULL);
}

pseq_result_t metadata_write_provenance_digests(pseq_writer_t *w, const char *tool, const char *command_prefix,
                                                int argc, char **argv, const char *inputs, const char *digests)
{
    char date[32], command[2048];
    pseq_utc_now(date);
    size_t used = (size_t)snprintf(command, sizeof command, "%s", command_prefix);
    for (int i = 0; i < argc && used < sizeof command; i++)
        used += (size_t)snprintf(command + used, sizeof command - used, " %s", argv[i]);
    pseq_kv_t p[] = { { "tool", tool },
                      { "version", pseq_version_string() },
                      { "command", command },
                      { "inputs", inputs },
                      { "time", date },
                      { "input_digests", digests } }; /* provenance revision 2 (spec/format.md §6.1) */
    return pseq_write_provenance(w, p, sizeof p / sizeof *p - !digests);
}
