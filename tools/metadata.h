/* metadata.h — session and provenance records as the commands that create
 * containers (capture record, import) write them, and their --session
 * KEY=VALUE option. */
#ifndef PSEQ_TOOLS_METADATA_H
#define PSEQ_TOOLS_METADATA_H

#include <stddef.h>

#include "pseq.h"
#include "pseq_records.h"

#define METADATA_MAX_SESSION 32

/* The user's --session entries; keys are malloc'd (metadata_free). */
typedef struct metadata_session {
    pseq_kv_t items[METADATA_MAX_SESSION];
    size_t count;
} metadata_session_t;

/* Take one --session KEY=VALUE (value borrowed from `text`): CLI_OK or a usage error. */
int metadata_session_arg(metadata_session_t *s, const char *text);
void metadata_free(metadata_session_t *s);

/* A session record: each default whose key the user did not give, then the
 * user's entries. */
pseq_result_t metadata_write_session(pseq_writer_t *w, const pseq_kv_t *defaults, size_t default_count,
                                     const metadata_session_t *user);

/* A provenance record: tool, version, the command line ("pseq" + argv), inputs, time. */
pseq_result_t metadata_write_provenance(pseq_writer_t *w, const char *tool, const char *command_prefix, int argc,
                                        char **argv, const char *inputs);
/* The same with the inputs' digests (pseq_input_digests; NULL: none). */
pseq_result_t metadata_write_provenance_digests(pseq_writer_t *w, const char *tool, const char *command_prefix,
                                                int argc, char **argv, const char *inputs, const char *digests);

#endif /* PSEQ_TOOLS_METADATA_H */
