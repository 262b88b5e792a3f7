/* provenance.c — see provenance.h. */
#include <stdlib.h>

#include "provenance.h"
#include "pseq_records.h"
#include "libformat/util/utc_time.h"

pseq_result_t capture_write_provenance(pseq_writer_t *w, const char *tool, const char *command, const char *options,
                                       const char *input)
{
    char when[PSEQ_UTC_SIZE], *digests = NULL;
    pseq_result_t rc = pseq_input_digests(&input, 1, &digests);
    if (rc)
        return rc;
    pseq_utc_now(when);
    pseq_kv_t kv[] = {
        { "tool", tool },
        { "version", pseq_version_string() },
        { "command", command ? command : tool },
        { "options", options },
        { "inputs", input },
        { "time", when },
        { "input_digests", digests }, /* revision 2 (spec/format.md §6.1) */
    };
    rc = pseq_write_provenance(w, kv, sizeof kv / sizeof kv[0]);
    free(digests);
    return rc;
}
