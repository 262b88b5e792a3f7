/* recover.c — pseq_recover: copy every intact record of a damaged or
 * unfinished file into a new one with a fresh index (spec/format.md §13).
 * The input is only read. */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "internal.h"

struct recover {
    pseq_writer_t *w;
    pseq_problem_fn fn;
    void *user;
    pseq_recover_report_t *rep;
    pseq_result_t rc; /* a write failure stops the walk */
};

static void tell(struct recover *rv, uint64_t offset, uint16_t kind, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));

static void tell(struct recover *rv, uint64_t offset, uint16_t kind, pseq_result_t code, const char *fmt, ...)
{
    if (!rv->fn)
        return;
    char msg[PSEQ_MESSAGE_SIZE];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    pseq_problem_t p = { offset, kind, code, msg };
    rv->fn(rv->user, &p);
}

static int on_record(void *user, const walk_item_t *it, const uint8_t *payload)
{
    struct recover *rv = user;
    const char *name = it->header_ok ? pseq_kind_name(it->header.kind) : NULL;
    if (it->code && it->header_ok && it->header.kind == PSEQ_KIND_INDEX) {
        /* An unfinished index is not data: it is rebuilt either way. */
        rv->rep->dropped_bytes += it->skipped;
        return 0;
    }
    if (it->code) {
        rv->rep->dropped++;
        rv->rep->dropped_bytes += it->skipped ? it->skipped : RECORD_HEADER_SIZE + pad64(it->header.stored_size);
        tell(rv, it->offset, it->header_ok ? it->header.kind : 0, it->code, "dropped %s record: %s",
             name ? name : "a damaged", it->message);
        return 0;
    }
    if (it->header.kind == PSEQ_KIND_INDEX) { /* rebuilt, not copied */
        rv->rep->dropped_bytes += RECORD_HEADER_SIZE + pad64(it->header.stored_size);
        return 0;
    }
    pseq_result_t rc = writer_append_stored(rv->w, &it->header, payload);
    if (rc) {
        rv->rc = rc;
        return 1;
    }
    rv->rep->kept++;
    return 0;
}

pseq_result_t recover_map(const pseq_context_t *ctx, const uint8_t *map, uint64_t size, const char *out_path,
                          const pseq_init_t *init, const pseq_writer_options_t *options, pseq_problem_fn fn,
                          void *user, pseq_recover_report_t *rep)
{
    memset(rep, 0, sizeof *rep);
    rep->input_bytes = size;
    struct recover rv = { NULL, fn, user, rep, PSEQ_OK };
    char msg[PSEQ_MESSAGE_SIZE];
    pseq_result_t rc = file_header_check(map, size, NULL, NULL, msg);
    /* A damaged file header is rewritten; only a file that is not ours at all,
     * or from another major version, is refused. */
    if (rc == PSEQ_ERR_BAD_MAGIC || rc == PSEQ_ERR_VERSION || size < FILE_HEADER_SIZE) {
        tell(&rv, 0, 0, rc, "%s", msg);
        return rc;
    }
    if (rc)
        tell(&rv, 0, 0, rc, "file header replaced: %s", msg);

    pseq_writer_options_t opt = PSEQ_WRITER_OPTIONS;
    if (options)
        opt = *options;
    rc = pseq_writer_open(&rv.w, out_path, init, &opt);
    if (!rc) {
        uint64_t index_offset, count, end = size & ~(uint64_t)(ALIGN - 1);
        if (footer_check(map, size, &index_offset, &count, msg) == PSEQ_OK)
            end = size - FOOTER_SIZE;
        else
            rep->dropped_bytes += size - end;
        walk_records(ctx, map, end, 1, on_record, &rv);
        rc = rv.rc;
        if (!rc)
            rc = pseq_writer_finish(rv.w);
    }
    if (rc)
        tell(&rv, 0, 0, rc, "%s", pseq_writer_message(rv.w));
    pseq_writer_close(&rv.w);
    return rc;
}

pseq_result_t pseq_recover(const char *in_path, const char *out_path, const pseq_init_t *init,
                           const pseq_writer_options_t *options, pseq_problem_fn fn, void *user,
                           pseq_recover_report_t *report_out)
{
    pseq_context_t ctx;
    pseq_result_t rc = context_init(&ctx, init);
    if (rc || !in_path || !out_path)
        return rc ? rc : PSEQ_ERR_INVALID_ARGUMENT;
    pseq_recover_report_t local;
    pseq_recover_report_t *rep = report_out ? report_out : &local;
    memset(rep, 0, sizeof *rep);
    const uint8_t *map;
    uint64_t size;
    char msg[PSEQ_MESSAGE_SIZE];
    if ((rc = map_file(in_path, &map, &size, msg))) {
        if (fn) {
            pseq_problem_t p = { 0, 0, rc, msg };
            fn(user, &p);
        }
        return rc;
    }
    rc = recover_map(&ctx, map, size, out_path, init, options, fn, user, rep);
    unmap_file(map, size);
    return rc;
}
