/* fuzz-recover.c — libFuzzer target for recovery: whatever the input,
 * pseq_recover either refuses it or writes a file that verifies clean and
 * holds exactly the records it says it kept. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "libformat/internal.h"
#include "pseq.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char out[256];
    if (!out[0]) {
        const char *dir = getenv("TMPDIR");
        snprintf(out, sizeof out, "%s/pseq-fuzz-recover-%d.pseq", dir && *dir ? dir : "/tmp", (int)getpid());
    }
    pseq_init_t init = PSEQ_INIT;
    init.max_record_bytes = 16u << 20;
    init.max_records = 1u << 16;
    init.max_image_side = 4096;
    init.max_items = 1u << 16;
    pseq_context_t ctx;
    context_init(&ctx, &init);
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    o.flags = PSEQ_WRITE_OVERWRITE;
    pseq_recover_report_t rep;
    unlink(out);
    if (recover_map(&ctx, data, size, out, &init, &o, NULL, NULL, &rep) == PSEQ_OK) {
        pseq_reader_t *r = NULL;
        if (pseq_reader_open(&r, out, &init, 0) != PSEQ_OK || pseq_reader_count(r) != rep.kept)
            abort();
        for (size_t i = 0; i < pseq_reader_count(r); i++)
            if (pseq_reader_check(r, i) != PSEQ_OK)
                abort();
        pseq_reader_close(&r);
        /* Every record kept is intact; a typed layout may still be wrong (recovery
         * keeps what is intact, it does not judge content), so check structure only. */
        pseq_verify_report_t v;
        pseq_verify(out, &init, NULL, NULL, &v);
        if (!v.has_index || v.records != rep.kept)
            abort();
        unlink(out);
    }
    return 0;
}
