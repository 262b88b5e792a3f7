/* verify.c — pseq_verify: check every byte of a file against the rules of
 * spec/format.md (§11), reporting each problem with its offset. */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "internal.h"
#include "verify_sphere_view.h"

struct verify {
    const pseq_context_t *ctx;
    pseq_problem_fn fn;
    void *user;
    pseq_verify_report_t *rep;
    pseq_result_t first;
    pseq_record_info_t *seen; /* intact records in file order, the index excluded */
    size_t seen_len, seen_cap;
    int seen_incomplete;      /* out of memory: the index comparison is skipped */
    uint64_t index_offset;    /* of the index the footer names, or UINT64_MAX */
    sphere_view_rule_t sphere_view; /* calibrations and sphere-view probes, checked after the walk */
    int sphere_view_incomplete;     /* out of memory: that rule is not checked */
};

static void problem(struct verify *v, uint64_t offset, uint16_t kind, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));

static void problem(struct verify *v, uint64_t offset, uint16_t kind, pseq_result_t code, const char *fmt, ...)
{
    char msg[PSEQ_MESSAGE_SIZE];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    v->rep->problems++;
    if (!v->first)
        v->first = code;
    if (v->fn) {
        pseq_problem_t p = { offset, kind, code, msg };
        v->fn(v->user, &p);
    }
}

static const char *kind_text(uint16_t kind)
{
    const char *n = pseq_kind_name(kind);
    return n ? n : "unknown-kind";
}

static void remember(struct verify *v, uint64_t offset, const record_header_t *h)
{
    if (v->seen_len == v->seen_cap) {
        size_t cap = v->seen_cap ? v->seen_cap * 2 : 256;
        pseq_record_info_t *g = ctx_alloc(v->ctx, cap * sizeof *g);
        if (!g) {
            if (!v->seen_incomplete)
                problem(v, offset, h->kind, PSEQ_ERR_OUT_OF_MEMORY,
                        "out of memory listing records: the index is not compared");
            v->seen_incomplete = 1;
            return;
        }
        if (v->seen_len)
            memcpy(g, v->seen, v->seen_len * sizeof *g);
        ctx_free(v->ctx, v->seen);
        v->seen = g;
        v->seen_cap = cap;
    }
    v->seen[v->seen_len++] = (pseq_record_info_t){
        .offset = offset, .kind = h->kind, .flags = h->flags, .codec = h->codec, .camera = h->camera,
        .frame = h->frame, .time_us = h->time_us, .stored_size = h->stored_size, .raw_size = h->raw_size,
        .payload_hash = h->payload_hash,
    };
}

/* Decode (if compressed) and check the typed layout of an intact record. */
static void check_content(struct verify *v, const walk_item_t *it, const uint8_t *payload)
{
    const record_header_t *h = &it->header;
    if (!pseq_kind_name(h->kind))
        return; /* unknown kinds are skipped (§12) */
    pseq_payload_t p = { payload, (size_t)h->raw_size, NULL };
    uint8_t *raw = NULL;
    char msg[PSEQ_MESSAGE_SIZE];
    pseq_result_t rc = PSEQ_OK;
    if (h->codec == PSEQ_CODEC_ZSTD) {
        raw = ctx_alloc(v->ctx, (size_t)h->raw_size + ALIGN);
        if (!raw)
            rc = report(msg, PSEQ_ERR_OUT_OF_MEMORY, "out of memory to decode %llu bytes",
                        (unsigned long long)h->raw_size);
        else {
            uint8_t *aligned = raw + (ALIGN - ((uintptr_t)raw % ALIGN)) % ALIGN;
            rc = zstd_decode(v->ctx, payload, (size_t)h->stored_size, aligned, (size_t)h->raw_size, msg);
            p.data = aligned;
        }
    }
    if (!rc)
        rc = typed_check(h->kind, h, &p, v->ctx, msg);
    if (rc) {
        v->rep->bad_records++;
        problem(v, it->offset, h->kind, rc, "%s record: %s", kind_text(h->kind), msg);
    } else if (!v->sphere_view_incomplete &&
               sphere_view_rule_note(&v->sphere_view, v->ctx, it->offset, h->kind, &p)) {
        problem(v, it->offset, h->kind, PSEQ_ERR_OUT_OF_MEMORY,
                "out of memory listing calibrations and sphere-view probes: their rule is not checked");
        v->sphere_view_incomplete = 1;
    }
    ctx_free(v->ctx, raw);
}

static int on_record(void *user, const walk_item_t *it, const uint8_t *payload)
{
    struct verify *v = user;
    if (it->code) {
        v->rep->bad_records++;
        problem(v, it->offset, it->header_ok ? it->header.kind : 0, it->code, "%s record: %s",
                it->header_ok ? kind_text(it->header.kind) : "damaged", it->message);
        return 0;
    }
    if (it->header.kind == PSEQ_KIND_INDEX) {
        if (it->offset != v->index_offset)
            problem(v, it->offset, PSEQ_KIND_INDEX, PSEQ_ERR_CORRUPT, "index record: not the one the footer names");
        return 0;
    }
    v->rep->records++;
    if (!pseq_kind_name(it->header.kind))
        v->rep->unknown_kinds++;
    remember(v, it->offset, &it->header);
    check_content(v, it, payload);
    return 0;
}

static void sphere_view_problem(void *user, uint64_t offset, const char *message)
{
    struct verify *v = user;
    v->rep->bad_records++;
    problem(v, offset, PSEQ_KIND_PROBE, PSEQ_ERR_CORRUPT, "probe record: %s", message);
}

static int same_entry(const pseq_record_info_t *a, const pseq_record_info_t *b)
{
    return a->offset == b->offset && a->kind == b->kind && a->flags == b->flags && a->codec == b->codec &&
           a->camera == b->camera && a->frame == b->frame && a->time_us == b->time_us &&
           a->stored_size == b->stored_size && a->raw_size == b->raw_size && a->payload_hash == b->payload_hash;
}

pseq_result_t verify_map(const pseq_context_t *ctx, const uint8_t *map, uint64_t size, pseq_problem_fn fn,
                         void *user, pseq_verify_report_t *rep)
{
    memset(rep, 0, sizeof *rep);
    struct verify v = { ctx, fn, user, rep, PSEQ_OK, NULL, 0, 0, 0, UINT64_MAX, { 0 }, 0 };
    char msg[PSEQ_MESSAGE_SIZE];
    pseq_result_t rc = file_header_check(map, size, NULL, NULL, msg);
    if (rc) {
        problem(&v, 0, 0, rc, "file header: %s", msg);
        if (rc == PSEQ_ERR_BAD_MAGIC || rc == PSEQ_ERR_VERSION || size < FILE_HEADER_SIZE)
            return v.first; /* not ours to judge further */
    }

    /* The footer and index first, so the walk knows where records end. */
    pseq_record_info_t *listed = NULL;
    size_t listed_count = 0;
    uint64_t end = size & ~(uint64_t)(ALIGN - 1);
    uint64_t footer_index, footer_count;
    int footer_ok = footer_check(map, size, &footer_index, &footer_count, msg) == PSEQ_OK;
    if (footer_ok)
        end = size - FOOTER_SIZE;
    rc = index_load(ctx, map, size, &listed, &listed_count, &v.index_offset, msg);
    if (rc)
        problem(&v, footer_ok ? footer_index : (size >= FOOTER_SIZE ? size - FOOTER_SIZE : 0), PSEQ_KIND_INDEX, rc,
                "%s: %s", footer_ok ? "index" : "footer", msg);
    rep->has_index = rc == PSEQ_OK;

    walk_records(ctx, map, end, 1, on_record, &v);
    if (!v.sphere_view_incomplete)
        sphere_view_rule_check(&v.sphere_view, sphere_view_problem, &v);
    sphere_view_rule_free(&v.sphere_view, ctx);

    if (rep->has_index && !v.seen_incomplete) {
        size_t n = listed_count < v.seen_len ? listed_count : v.seen_len;
        for (size_t i = 0; i < n; i++)
            if (!same_entry(&listed[i], &v.seen[i])) {
                problem(&v, v.index_offset, PSEQ_KIND_INDEX, PSEQ_ERR_CORRUPT,
                        "index entry %zu does not match the record at offset %llu", i,
                        (unsigned long long)v.seen[i].offset);
                break;
            }
        if (listed_count != v.seen_len)
            problem(&v, v.index_offset, PSEQ_KIND_INDEX, PSEQ_ERR_CORRUPT,
                    "index lists %zu records, the file holds %zu intact ones", listed_count, v.seen_len);
    }
    ctx_free(ctx, listed);
    ctx_free(ctx, v.seen);
    return v.first;
}

pseq_result_t pseq_verify(const char *path, const pseq_init_t *init, pseq_problem_fn fn, void *user,
                          pseq_verify_report_t *report_out)
{
    pseq_context_t ctx;
    pseq_result_t rc = context_init(&ctx, init);
    if (rc || !path)
        return rc ? rc : PSEQ_ERR_INVALID_ARGUMENT;
    pseq_verify_report_t local;
    pseq_verify_report_t *rep = report_out ? report_out : &local;
    memset(rep, 0, sizeof *rep);
    const uint8_t *map;
    uint64_t size;
    char msg[PSEQ_MESSAGE_SIZE];
    if ((rc = map_file(path, &map, &size, msg))) {
        rep->problems = 1;
        if (fn) {
            pseq_problem_t p = { 0, 0, rc, msg };
            fn(user, &p);
        }
        return rc;
    }
    rc = verify_map(&ctx, map, size, fn, user, rep);
    unmap_file(map, size);
    return rc;
}
