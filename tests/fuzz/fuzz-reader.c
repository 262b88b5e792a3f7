/* fuzz-reader.c — libFuzzer target for the reader: open from memory (with the
 * index, and by scanning), load and type-check every record, read key/value
 * lists, and verify. Limits are small so hostile sizes are cut short. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "libformat/internal.h"
#include "pseq.h"
#include "pseq_records.h"

static void exercise(const uint8_t *data, size_t size, uint32_t flags, const pseq_init_t *init)
{
    pseq_reader_t *r = NULL;
    if (pseq_reader_open_memory(&r, data, size, init, flags) == PSEQ_OK) {
        size_t n = pseq_reader_count(r);
        for (size_t i = 0; i < n; i++) {
            pseq_record_info_t info;
            pseq_reader_info(r, i, &info);
            pseq_payload_t p;
            if (pseq_reader_load(r, i, &p) == PSEQ_OK) {
                pseq_parse_any(info.kind, &p, init);
                pseq_payload_release(r, &p);
            }
            if (info.kind == PSEQ_KIND_SESSION || info.kind == PSEQ_KIND_PROVENANCE) {
                pseq_kv_list_t kv;
                if (pseq_read_kv(r, i, &kv) == PSEQ_OK)
                    pseq_kv_list_free(r, &kv);
            }
            size_t at;
            pseq_reader_find(r, info.kind, info.camera, info.frame, 0, &at);
        }
        size_t cal;
        pseq_find_calibration(r, 0, 0, &cal);
    }
    pseq_reader_close(&r);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    pseq_init_t init = PSEQ_INIT;
    init.max_record_bytes = 16u << 20;
    init.max_records = 1u << 16;
    init.max_image_side = 4096;
    init.max_items = 1u << 16;
    exercise(data, size, 0, &init);
    exercise(data, size, PSEQ_OPEN_SCAN, &init);
    pseq_context_t ctx;
    context_init(&ctx, &init);
    pseq_verify_report_t rep;
    verify_map(&ctx, data, size, NULL, NULL, &rep);
    return 0;
}
