/* internal.h — what the files of libpseq share and nothing outside sees:
 * the byte layout constants of spec/format.md, little-endian access,
 * the allocator and limits, and the one error-reporting helper. Never installed. */
#ifndef PSEQ_INTERNAL_H
#define PSEQ_INTERNAL_H

#include <stdarg.h>
#include <stdint.h>
#include <string.h>

#include "pseq.h"
#include "pseq_records.h"

/* ---- spec/format.md §2: file header ---- */
#define FILE_HEADER_SIZE 64
static const uint8_t FILE_MAGIC[8] = { 0x89, 'P', 'S', 'Q', 0x0D, 0x0A, 0x1A, 0x0A };
#define FH_MAGIC 0
#define FH_MAJOR 8
#define FH_MINOR 10
#define FH_HEADER_SIZE 12
#define FH_FLAGS 16
#define FH_FILE_ID 24
#define FH_CREATED_US 40
#define FH_RESERVED 48
#define FH_HASH 56

/* ---- §3: records ---- */
#define ALIGN 64u
#define RECORD_HEADER_SIZE 64
static const uint8_t RECORD_MAGIC[4] = { 'P', 'R', 'E', 'C' };
#define RH_MAGIC 0
#define RH_KIND 4
#define RH_FLAGS 6
#define RH_CODEC 8
#define RH_RESERVED 9 /* 3 bytes */
#define RH_CAMERA 12
#define RH_FRAME 16
#define RH_TIME 24
#define RH_STORED 32
#define RH_RAW 40
#define RH_PAYLOAD_HASH 48
#define RH_HASH 56

/* ---- §8: index entries ---- */
#define INDEX_ENTRY_SIZE 64
#define IE_OFFSET 0
#define IE_KIND 8
#define IE_FLAGS 10
#define IE_CODEC 12
#define IE_CAMERA 16
#define IE_FRAME 24
#define IE_TIME 32
#define IE_STORED 40
#define IE_RAW 48
#define IE_PAYLOAD_HASH 56

/* ---- §8: footer ---- */
#define FOOTER_SIZE 64
static const uint8_t FOOTER_MAGIC[8] = { 'P', 'S', 'E', 'Q', 'E', 'N', 'D', '\n' };
#define FT_INDEX_OFFSET 0
#define FT_RECORD_COUNT 8
#define FT_FILE_SIZE 16
#define FT_HEADER_HASH 24
#define FT_RESERVED 32
#define FT_HASH 48
#define FT_MAGIC 56

static inline uint64_t pad64(uint64_t n)
{
    return (n + (ALIGN - 1)) & ~(uint64_t)(ALIGN - 1);
}

/* Little-endian access (the host is little-endian, checked by configure,
 * but unaligned access goes through memcpy). */
static inline uint16_t rd16(const uint8_t *p)
{
    uint16_t v;
    memcpy(&v, p, 2);
    return v;
}
static inline uint32_t rd32(const uint8_t *p)
{
    uint32_t v;
    memcpy(&v, p, 4);
    return v;
}
static inline uint64_t rd64(const uint8_t *p)
{
    uint64_t v;
    memcpy(&v, p, 8);
    return v;
}
static inline int64_t rdi64(const uint8_t *p)
{
    int64_t v;
    memcpy(&v, p, 8);
    return v;
}
static inline double rdf64(const uint8_t *p)
{
    double v;
    memcpy(&v, p, 8);
    return v;
}
static inline void wr16(uint8_t *p, uint16_t v) { memcpy(p, &v, 2); }
static inline void wr32(uint8_t *p, uint32_t v) { memcpy(p, &v, 4); }
static inline void wr64(uint8_t *p, uint64_t v) { memcpy(p, &v, 8); }
static inline void wri64(uint8_t *p, int64_t v) { memcpy(p, &v, 8); }
static inline void wrf64(uint8_t *p, double v) { memcpy(p, &v, 8); }

/* ---- the allocator and limits every handle carries ---- */
typedef struct pseq_context {
    void *(*alloc)(void *user, size_t n);
    void (*free)(void *user, void *p);
    void *user;
    uint64_t max_record_bytes;
    uint64_t max_records;
    uint32_t max_image_side;
    uint32_t max_items;
} pseq_context_t;

#define DEFAULT_MAX_RECORD_BYTES (64ull << 30)
#define DEFAULT_MAX_RECORDS (1ull << 26)
#define DEFAULT_MAX_IMAGE_SIDE 32768u
#define DEFAULT_MAX_ITEMS (1u << 24)

/* Fill ctx from init (NULL: defaults); PSEQ_ERR_INVALID_ARGUMENT if init's
 * size field is wrong. */
pseq_result_t context_init(pseq_context_t *ctx, const pseq_init_t *init);
void *ctx_alloc(const pseq_context_t *ctx, size_t n);
void *ctx_calloc(const pseq_context_t *ctx, size_t n);
void ctx_free(const pseq_context_t *ctx, void *p);
char *ctx_strdup(const pseq_context_t *ctx, const char *s);

/* Format a message into buf (size PSEQ_MESSAGE_SIZE) and return code. */
pseq_result_t report(char *buf, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* ---- a decoded record header (§3) ---- */
typedef struct record_header {
    uint16_t kind, flags;
    uint8_t codec;
    uint32_t camera;
    int64_t frame, time_us;
    uint64_t stored_size, raw_size, payload_hash;
} record_header_t;

/* A record's header as a caller asks for it (sizes and hash still to come). */
static inline record_header_t record_header_start(const pseq_record_header_t *h, int codec)
{
    record_header_t r = { .kind = h->kind, .flags = h->flags, .codec = (uint8_t)codec, .camera = h->camera,
                          .frame = h->frame, .time_us = h->time_us };
    return r;
}

/* Decode and check the 64 bytes at p: magic, header hash, reserved bytes,
 * codec, sizes against limits. On failure writes a message (without offset). */
pseq_result_t record_header_decode(const uint8_t *p, const pseq_context_t *ctx, record_header_t *h,
                                   char *msg);
void record_header_encode(const record_header_t *h, uint8_t out[RECORD_HEADER_SIZE]);

/* XXH3-64 of the stored payload and its zero padding, as in §3. */
uint64_t payload_hash(const uint8_t *payload, uint64_t stored_size);

/* Decompress a zstd payload into dst of exactly raw_size bytes. */
pseq_result_t zstd_decode(const pseq_context_t *ctx, const void *src, size_t stored, void *dst,
                          size_t raw_size, char *msg);

/* ---- sequential walking (§10), shared by verify, recover and scan-open ---- */
typedef struct walk_item {
    uint64_t offset;        /* of the record header, or of the damaged region */
    record_header_t header; /* valid when code == PSEQ_OK or code is a payload problem */
    pseq_result_t code;     /* PSEQ_OK: intact record */
    int header_ok;          /* the header itself was intact */
    uint64_t skipped;       /* bytes passed over to reach the next record (damage) */
    char message[PSEQ_MESSAGE_SIZE];
} walk_item_t;

/* Called for each record found (intact or damaged); return non-zero to stop. */
typedef int (*walk_fn)(void *user, const walk_item_t *item, const uint8_t *payload);

/* Walk records from FILE_HEADER_SIZE up to `end`. After a damaged header it
 * resynchronises at the next 64-byte boundary holding a valid record header.
 * Checks payload hashes when check_payloads. */
void walk_records(const pseq_context_t *ctx, const uint8_t *map, uint64_t end, int check_payloads,
                  walk_fn fn, void *user);

/* Validate the file header at map[0..63]; returns code with message. */
pseq_result_t file_header_check(const uint8_t *map, uint64_t size, uint16_t *major, uint16_t *minor,
                                char *msg);

/* Validate the footer and locate the index: on success *index_offset and
 * *record_count are set. */
pseq_result_t footer_check(const uint8_t *map, uint64_t size, uint64_t *index_offset,
                           uint64_t *record_count, char *msg);

/* Check the footer, the index record and every entry (§8), and return the
 * entries in file order (allocated with ctx; *records NULL when *count is 0
 * is not guaranteed: always free it). */
pseq_result_t index_load(const pseq_context_t *ctx, const uint8_t *map, uint64_t size,
                         pseq_record_info_t **records, size_t *count, uint64_t *index_offset, char *msg);

/* Decode one 64-byte index entry into info; check reserved bytes. */
pseq_result_t index_entry_decode(const uint8_t *p, pseq_record_info_t *info);
void index_entry_encode(const pseq_record_info_t *info, uint8_t out[INDEX_ENTRY_SIZE]);

/* Typed-layout helpers for rec_*.c. */
pseq_result_t payload_check_fixed(const pseq_payload_t *p, uint32_t min_fixed, uint32_t *fixed);
/* A region [off, off+len) of the payload: inside, 64-aligned when required. */
int payload_region_ok(const pseq_payload_t *p, uint64_t off, uint64_t len, int aligned);

/* Encode-and-append for typed writers: the fixed part plus up to 4 regions,
 * each placed at its 64-aligned offset. */
typedef struct layout_part {
    const void *data;
    uint64_t size;
    uint64_t offset; /* filled by layout_place */
} layout_part_t;
/* Place parts after a fixed part of `fixed` bytes; returns the total payload size. */
uint64_t layout_place(uint64_t fixed, layout_part_t *parts, size_t count, int aligned);
pseq_result_t layout_append(pseq_writer_t *w, const pseq_record_header_t *h, const uint8_t *fixed,
                            uint64_t fixed_size, const layout_part_t *parts, size_t count);
/* The payload as a gather list: the fixed part, then each part after the
 * zeros that align it; `spans` holds LAYOUT_MAX_SPANS(count). Returns how many. */
#define LAYOUT_MAX_SPANS(count) (1 + 2 * (count))
size_t layout_spans(const uint8_t *fixed, uint64_t fixed_size, const layout_part_t *parts, size_t count,
                    pseq_span_t *spans);

/* Check a record's payload against its kind's typed layout, and the record
 * header's camera/frame/time against the payload (rec_any.c). */
pseq_result_t typed_check(uint16_t kind, const record_header_t *h, const pseq_payload_t *p,
                          const pseq_context_t *ctx, char *msg);

/* The numbers of a parsed record against spec/format.md §6 (rec_values.c):
 * PSEQ_OK, or PSEQ_ERR_CORRUPT with the field and its value in `msg`. */
pseq_result_t values_camera(const pseq_camera_t *c, char *msg);
pseq_result_t values_calibration(const pseq_calibration_t *c, char *msg);
pseq_result_t values_raw_frame(const pseq_raw_frame_t *f, char *msg);
pseq_result_t values_tracking(const pseq_tracking_t *t, char *msg);
pseq_result_t values_tracking_uncertainty(const pseq_tracking_uncertainty_list_t *t, char *msg);
pseq_result_t values_probe(const pseq_probe_t *p, char *msg);
pseq_result_t values_volume(const pseq_volume_t *v, char *msg);
pseq_result_t values_light_tables(const pseq_light_tables_t *t, char *msg); /* rec_light_tables.c */
/* A probe set's numbers (§6.12): as a volume's, but z only non-decreasing. */
pseq_result_t values_probe_set(const pseq_volume_t *v, char *msg);

/* Map a whole file read-only (size 0: *map NULL); message names the problem. */
pseq_result_t map_file(const char *path, const uint8_t **map, uint64_t *size, char *msg);
void unmap_file(const uint8_t *map, uint64_t size);

/* verify and recover over bytes in memory (the public calls map the file first). */
pseq_result_t verify_map(const pseq_context_t *ctx, const uint8_t *map, uint64_t size, pseq_problem_fn fn,
                         void *user, pseq_verify_report_t *rep);
pseq_result_t recover_map(const pseq_context_t *ctx, const uint8_t *map, uint64_t size, const char *out_path,
                          const pseq_init_t *init, const pseq_writer_options_t *options, pseq_problem_fn fn,
                          void *user, pseq_recover_report_t *rep);

/* The geometry part (bytes 0..127) of volume and volume-coded records
 * (§6.8, §6.10), shared by both; decode checks mapping, sizes, pixel type
 * and viewing. volume_entries_ok checks the axis is a unit vector and z
 * strictly increasing and finite. */
void volume_geometry_encode(const pseq_volume_t *v, uint8_t f[128]);
pseq_result_t volume_geometry_decode(const uint8_t *d, pseq_volume_t *v);
int volume_entries_ok(const pseq_volume_t *v);
/* strict: z strictly increasing (volume, §6.8); else non-decreasing (probe set, §6.12). */
int volume_entries_ordered(const pseq_volume_t *v, int strict);
/* The volume codec for record kind `kind` (PSEQ_KIND_VOLUME or
 * PSEQ_KIND_PROBE_SET, §6.12: the same bytes, z only non-decreasing). */
pseq_result_t volume_kind_write(pseq_writer_t *w, const pseq_volume_t *v, int codec, uint16_t kind);
pseq_result_t volume_kind_start(pseq_writer_t *w, const pseq_volume_t *v, int codec, int reserve, uint16_t kind);
pseq_result_t volume_kind_parse(const pseq_payload_t *p, pseq_volume_t *v, int strict);

/* Writer internals used by recover and copy. */
pseq_result_t writer_append_stored(pseq_writer_t *w, const record_header_t *h, const uint8_t *stored);
/* The same, handing the stored bytes over `piece` bytes at a time (0: at
 * once) and calling done(user, piece) after each (PSEQ_OPEN_STREAM copies). */
pseq_result_t writer_append_stored_pieces(pseq_writer_t *w, const record_header_t *h, const uint8_t *stored,
                                          size_t piece, void (*done)(void *user, const uint8_t *p, size_t n),
                                          void *user);
/* The open record's payload will be `total` bytes (lets zstd size its window). */
void writer_pledge(pseq_writer_t *w, uint64_t total);
/* Payload bytes put into the open record so far. */
uint64_t writer_open_size(const pseq_writer_t *w);
/* Set the writer's message and return code. */
pseq_result_t writer_fail(pseq_writer_t *w, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
const pseq_context_t *reader_context(const pseq_reader_t *r);
const pseq_context_t *writer_context(const pseq_writer_t *w);
/* A zstd encoder that allocates through ctx (ZSTD_CCtx; free with ZSTD_freeCCtx). */
struct ZSTD_CCtx_s *writer_cctx_new(const pseq_context_t *ctx);
/* Mark e's record as refused (a typed stager's bad argument): appending it fails with `what`. */
pseq_result_t encoded_refuse(pseq_encoded_t *e, pseq_result_t rc, const char *what);
/* The codec and zstd level records take by default (pseq_writer_set_codec). */
void writer_default_codec(const pseq_writer_t *w, int *codec, int *zstd_level);

#endif /* PSEQ_INTERNAL_H */
