/* pseq.h — libpseq, the probeseq container library: result codes, the
 * initializer, the streaming writer, the indexed reader, verify and recover.
 *
 * The byte layout is specified in spec/format.md; this header never exposes
 * it. Typed record helpers are in pseq_records.h, mappings in pseq_mapping.h,
 * pixel encodings in pseq_pixel.h.
 *
 * Conventions:
 *  - Every function that can fail returns a pseq_result_t (PSEQ_OK = 0) and
 *    delivers data through out-parameters.
 *  - Handles are opaque. `*_close(&h)` accepts NULL or a pointer to NULL and
 *    sets the handle to NULL.
 *  - A handle keeps a message with the values behind its last error
 *    (pseq_reader_message, pseq_writer_message). As in SQLite, a failing open
 *    still returns a handle (unless memory ran out) so the message can be
 *    read; close it in every case.
 *  - Handles are not thread-safe; use one per thread, except that pointers
 *    returned by pseq_reader_map may be read from any thread.
 */
#ifndef PSEQ_H
#define PSEQ_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(PSEQ_BUILDING_LIBRARY) && defined(__GNUC__)
#define PSEQ_EXPORT __attribute__((visibility("default")))
#else
#define PSEQ_EXPORT
#endif

/* Every message buffer the libraries fill (a `char message[...]` argument,
 * pseq_reader_message) holds one line of at most this many bytes. */
#define PSEQ_MESSAGE_SIZE 512

/* ---- Result codes. Append-only: values are never renumbered. ---- */
typedef int32_t pseq_result_t;
enum {
    PSEQ_OK = 0,
    PSEQ_ERR_INVALID_ARGUMENT = 1, /* a caller passed something unusable */
    PSEQ_ERR_OUT_OF_MEMORY = 2,
    PSEQ_ERR_IO = 3,               /* open/read/write/rename failed (errno in message) */
    PSEQ_ERR_BAD_MAGIC = 4,        /* not a probeseq container */
    PSEQ_ERR_VERSION = 5,          /* unsupported major version */
    PSEQ_ERR_TRUNCATED = 6,        /* the file ends inside a structure */
    PSEQ_ERR_CHECKSUM = 7,         /* a stored hash does not match the bytes */
    PSEQ_ERR_CORRUPT = 8,          /* a structural rule is broken */
    PSEQ_ERR_DECOMPRESS = 9,       /* zstd failed or produced the wrong size */
    PSEQ_ERR_LIMIT = 10,           /* a size or count exceeds the configured limits */
    PSEQ_ERR_NO_INDEX = 11,        /* footer or index missing: run pseq recover */
    PSEQ_ERR_NOT_FOUND = 12,       /* no record matches */
    PSEQ_ERR_UNSUPPORTED = 13,     /* unknown codec, mapping, pixel type; compressed map */
    PSEQ_ERR_EXISTS = 14,          /* the output (or its .partial) already exists */
    PSEQ_ERR_COMPRESS = 15,        /* zstd failed while writing */
    PSEQ_ERR_BUFFER_TOO_SMALL = 16,
    PSEQ_ERR_WRONG_KIND = 17,      /* a typed helper was given another kind of record */
    PSEQ_ERR_STATE = 18            /* call out of order (e.g. append while a record is open) */
};

/* Static English text for a code; never NULL. */
PSEQ_EXPORT const char *pseq_strerror(pseq_result_t code);

/* "probeseq 0.1.0, format 1.0" — static. */
PSEQ_EXPORT const char *pseq_version_string(void);
#define PSEQ_FORMAT_MAJOR 1
#define PSEQ_FORMAT_MINOR 0

/* ---- Pre-flight estimates ----
 * What a long operation will need, worked out from its options and the
 * sizes in its input before it allocates or writes anything large, so that
 * a caller can refuse a request that cannot finish (a 193 GB output on a
 * disk with 78 GB free, a grid that outgrows memory). Figures are upper
 * estimates, not exact. */
typedef struct pseq_estimate {
    double memory_bytes; /* peak heap of the operation */
    double output_bytes; /* bytes written under `output` (uncompressed where a codec may shrink them) */
    const char *output;  /* the output file (its folder is where the bytes go); NULL: none */
} pseq_estimate_t;
/* A caller's verdict on an estimate, called once before the work starts:
 * 0 to go on; non-zero to refuse, with one line (the figures) in `why`.
 * The operation then returns PSEQ_ERR_LIMIT with that line as its message. */
typedef int (*pseq_preflight_fn)(void *user, const pseq_estimate_t *estimate, char *why, size_t why_size);

/* ---- Record kinds (spec/format.md §5). Values are part of the format. ---- */
enum {
    PSEQ_KIND_SESSION = 1,
    PSEQ_KIND_CAMERA = 2,
    PSEQ_KIND_CALIBRATION = 3,
    PSEQ_KIND_RAW_FRAME = 4,
    PSEQ_KIND_EXPOSURE_STACK = 5,
    PSEQ_KIND_TRACKING = 6,
    PSEQ_KIND_PROBE = 7,
    PSEQ_KIND_VOLUME = 8,
    PSEQ_KIND_PROVENANCE = 9,
    PSEQ_KIND_GAP = 10,
    PSEQ_KIND_VOLUME_CODED = 11, /* a probe volume stored by a transform codec (§6.10) */
    PSEQ_KIND_LIGHT_TABLES = 12, /* a volume's light sampling tables and sources, built once (§6.11) */
    PSEQ_KIND_PROBE_SET = 13,    /* probes anywhere, for environment3D (§6.12) */
    PSEQ_KIND_TRACKING_UNCERTAINTY = 15, /* per-sample covariance of estimated tracking (§6.13) */
    PSEQ_KIND_INDEX = 255
};
/* "raw-frame" etc., or NULL for a kind this library does not know. */
PSEQ_EXPORT const char *pseq_kind_name(uint16_t kind);

/* Record header flags (spec/format.md §4). */
#define PSEQ_RECORD_GROUND_TRUTH 0x0001u /* simulator's noise-free truth, for tests */

/* Payload codecs. */
enum { PSEQ_CODEC_NONE = 0, PSEQ_CODEC_ZSTD = 1 };

#define PSEQ_NO_CAMERA UINT32_MAX
#define PSEQ_NO_FRAME INT64_MIN
#define PSEQ_ANY_CAMERA (UINT32_MAX - 1)
#define PSEQ_ANY_FRAME (INT64_MIN + 1)
#define PSEQ_ANY_KIND 0

/* ---- Initializer: allocator and limits. ----
 * Fill with PSEQ_INIT (zero limits mean the defaults below). Pass NULL
 * wherever a pseq_init_t * is taken to use malloc/free and the defaults. */
typedef struct pseq_init {
    size_t size;                          /* sizeof(pseq_init_t) */
    void *(*alloc)(void *user, size_t n); /* NULL: malloc */
    void (*free)(void *user, void *p);    /* NULL: free */
    void *user;
    uint64_t max_record_bytes; /* largest stored or unpacked payload; default 64 GiB */
    uint64_t max_records;      /* most records in a file; default 2^26 */
    uint32_t max_image_side;   /* widest or tallest image; default 32768 */
    uint32_t max_items;        /* most entries in a table (keys, samples, exposures); default 2^24 */
} pseq_init_t;
#define PSEQ_INIT { sizeof(pseq_init_t), NULL, NULL, NULL, 0, 0, 0, 0 }

/* ---- What is known about one record (from the index, or its header). ---- */
typedef struct pseq_record_info {
    uint64_t offset;       /* of the record header in the file */
    uint16_t kind;
    uint16_t flags;
    uint8_t codec;
    uint32_t camera;       /* PSEQ_NO_CAMERA when not per camera */
    int64_t frame;         /* PSEQ_NO_FRAME when not per frame */
    int64_t time_us;       /* microseconds; 0 when it has no time */
    uint64_t stored_size;  /* payload bytes in the file (after compression) */
    uint64_t raw_size;     /* payload bytes after decoding */
    uint64_t payload_hash; /* XXH3-64 of the stored payload and its padding */
} pseq_record_info_t;

/* ================================ Writer ================================ */
typedef struct pseq_writer pseq_writer_t;

/* When the writer asks the kernel to make data durable. Handing bytes to the
 * kernel (flush) is enough to survive the writer being killed; fsync is for
 * power loss. Policy: spec/format.md §9 and README. */
enum {
    PSEQ_SYNC_AT_CLOSE = 0,   /* fsync once, before the rename (default) */
    PSEQ_SYNC_NEVER = 1,      /* never fsync (scratch files, tests) */
    PSEQ_SYNC_EVERY_FLUSH = 2 /* fsync at every pseq_writer_flush too */
};

/* Writer flags. */
#define PSEQ_WRITE_OVERWRITE 0x1u /* the final rename may replace an existing file */
#define PSEQ_WRITE_IN_PLACE 0x2u  /* write straight to path, no .partial name */
#define PSEQ_WRITE_SPARSE 0x4u    /* leave holes for 64 KiB runs of zero payload bytes */

typedef struct pseq_writer_options {
    size_t size;           /* sizeof(pseq_writer_options_t) */
    uint8_t codec;         /* default codec for records: PSEQ_CODEC_NONE or _ZSTD */
    int zstd_level;        /* default 1 */
    uint32_t sync;         /* PSEQ_SYNC_* */
    uint32_t flush_every;  /* flush after this many records; 0: only explicit flushes */
    uint32_t flags;        /* PSEQ_WRITE_* */
    int zstd_workers;      /* zstd worker threads for large records; 0: none */
} pseq_writer_options_t;
#define PSEQ_WRITER_OPTIONS { sizeof(pseq_writer_options_t), PSEQ_CODEC_ZSTD, 1, PSEQ_SYNC_AT_CLOSE, 0, 0, 0 }

/* How one record is to be written. codec -1 and level 0 take the writer's. */
typedef struct pseq_record_header {
    uint16_t kind;
    uint16_t flags;
    uint32_t camera;  /* PSEQ_NO_CAMERA */
    int64_t frame;    /* PSEQ_NO_FRAME */
    int64_t time_us;
    int codec;        /* -1: the writer's default */
    int zstd_level;   /* 0: the writer's default */
} pseq_record_header_t;
#define PSEQ_RECORD_HEADER(kind_) { (kind_), 0, PSEQ_NO_CAMERA, PSEQ_NO_FRAME, 0, -1, 0 }

/* A piece of a payload given as a gather list. data NULL means `size` zero bytes. */
typedef struct pseq_span {
    const void *data;
    size_t size;
} pseq_span_t;

/* Create a container at `path`. Unless PSEQ_WRITE_IN_PLACE, bytes go to
 * "<path>.partial", created exclusively (PSEQ_ERR_EXISTS if it is there: an
 * interrupted write that may need pseq recover), and are renamed to `path` by
 * pseq_writer_finish. Without PSEQ_WRITE_OVERWRITE an existing `path` is
 * PSEQ_ERR_EXISTS at open. `init` and `options` may be NULL. On failure *w is
 * still set (unless out of memory) so pseq_writer_message can be read. */
PSEQ_EXPORT pseq_result_t pseq_writer_open(pseq_writer_t **w, const char *path,
                                           const pseq_init_t *init,
                                           const pseq_writer_options_t *options);

/* Append one record whose payload is the concatenation of `parts`. */
PSEQ_EXPORT pseq_result_t pseq_writer_append(pseq_writer_t *w, const pseq_record_header_t *h,
                                             const pseq_span_t *parts, size_t part_count);

/* Streaming: begin a record, put its payload in pieces of any size, end it.
 * Memory stays bounded whatever the record's size; nothing else may be
 * appended between begin and end. */
PSEQ_EXPORT pseq_result_t pseq_writer_begin(pseq_writer_t *w, const pseq_record_header_t *h);
PSEQ_EXPORT pseq_result_t pseq_writer_put(pseq_writer_t *w, const void *data, size_t size);
PSEQ_EXPORT pseq_result_t pseq_writer_end(pseq_writer_t *w);

/* A record written later, in place, while other records follow it: reserve
 * its header and `size` payload bytes (stored uncompressed) at the current
 * end; fill the payload in order, from its start, with any number of
 * records appended meanwhile; fill_end checks that all `size` bytes came and
 * completes the header (data NULL fills zeros). Assembly writes a frame's probe record and its slice
 * of the volume record at once this way, without a scratch copy. One
 * reservation at a time; finishing the writer before fill_end fails. */
PSEQ_EXPORT pseq_result_t pseq_writer_reserve(pseq_writer_t *w, const pseq_record_header_t *h, uint64_t size);
PSEQ_EXPORT pseq_result_t pseq_writer_fill(pseq_writer_t *w, const void *data, size_t size);
PSEQ_EXPORT pseq_result_t pseq_writer_fill_end(pseq_writer_t *w);

/* Change the default codec (PSEQ_CODEC_NONE or _ZSTD) and zstd level (0:
 * keep the current one) for the records appended from now on, e.g. by the
 * typed writers, which take the writer's default. */
PSEQ_EXPORT pseq_result_t pseq_writer_set_codec(pseq_writer_t *w, int codec, int zstd_level);

/* Hand every complete record to the kernel (and fsync under
 * PSEQ_SYNC_EVERY_FLUSH). After it returns, a killed writer leaves a file from
 * which pseq_recover restores every record appended so far. */
PSEQ_EXPORT pseq_result_t pseq_writer_flush(pseq_writer_t *w);

/* Number of records appended so far (the index not counted). */
PSEQ_EXPORT uint64_t pseq_writer_count(const pseq_writer_t *w);
/* Bytes written so far (header and records). */
PSEQ_EXPORT uint64_t pseq_writer_bytes(const pseq_writer_t *w);

/* Write the index and footer, sync per policy, close the file and rename it
 * into place. On failure the .partial file is removed and nothing appears at
 * the path; the handle keeps the message. Either way close it afterwards. */
PSEQ_EXPORT pseq_result_t pseq_writer_finish(pseq_writer_t *w);

/* Free the writer and set *w to NULL; accepts NULL. A writer that was not
 * finished is abandoned: its .partial file is removed (an in-place file is
 * left as it is). */
PSEQ_EXPORT void pseq_writer_close(pseq_writer_t **w);

/* The message behind the last error, with values; "" if none. Borrowed. */
PSEQ_EXPORT const char *pseq_writer_message(const pseq_writer_t *w);

/* ---- Records encoded away from the writer ----
 * A record's payload staged (copied), compressed and hashed apart from the
 * writer, then appended when the caller chooses: `pseq capture record`
 * compresses frames on a pool of threads while one thread appends them in
 * arrival order. The stored bytes are those pseq_writer_append would store
 * (spec/format.md §3); zstd is kept only where it makes the payload smaller
 * (else the record is stored with codec none), as for small records.
 *
 * A pseq_encoded_t holds one record and keeps its buffer and zstd context
 * for the next. Its calls may run on any thread, one at a time per
 * pseq_encoded_t; it only reads the writer when opened (allocator, limits,
 * default codec and level at that moment) and when appended. */
typedef struct pseq_encoded pseq_encoded_t;
PSEQ_EXPORT pseq_result_t pseq_encoded_open(pseq_encoded_t **e, const pseq_writer_t *w);
PSEQ_EXPORT void pseq_encoded_close(pseq_encoded_t **e);
/* Copy the record's header and payload (the concatenation of `parts`; data
 * NULL: zeros) in; `h`'s codec -1 and level 0 take the writer's defaults.
 * PSEQ_ERR_INVALID_ARGUMENT, PSEQ_ERR_LIMIT (larger than max_record_bytes),
 * PSEQ_ERR_OUT_OF_MEMORY. */
PSEQ_EXPORT pseq_result_t pseq_encoded_stage(pseq_encoded_t *e, const pseq_record_header_t *h,
                                             const pseq_span_t *parts, size_t part_count);
/* As pseq_encoded_stage, without the copy: the payload is the `size` bytes
 * at `payload`, lent until pseq_encoded_compress returns (unchanged till
 * then). */
PSEQ_EXPORT pseq_result_t pseq_encoded_stage_lent(pseq_encoded_t *e, const pseq_record_header_t *h,
                                                  const void *payload, size_t size);
/* Compress (per the codec) and hash the staged payload. PSEQ_ERR_STATE if
 * nothing is staged; PSEQ_ERR_COMPRESS. */
PSEQ_EXPORT pseq_result_t pseq_encoded_compress(pseq_encoded_t *e);
/* Append the compressed record; `e` keeps it (it may be appended again,
 * to another writer). PSEQ_ERR_STATE if not compressed; else as
 * pseq_writer_append. */
PSEQ_EXPORT pseq_result_t pseq_writer_append_encoded(pseq_writer_t *w, const pseq_encoded_t *e);
/* Payload bytes as stored: compressed or not (after pseq_encoded_compress). */
PSEQ_EXPORT uint64_t pseq_encoded_stored_size(const pseq_encoded_t *e);
/* The message behind the last error; "" if none. Borrowed. */
PSEQ_EXPORT const char *pseq_encoded_message(const pseq_encoded_t *e);

/* ================================ Reader ================================ */
typedef struct pseq_reader pseq_reader_t;

/* Reader flags. */
#define PSEQ_OPEN_SCAN 0x1u       /* no usable index: walk the records instead */
#define PSEQ_OPEN_NO_VERIFY 0x2u  /* skip payload checksums in pseq_reader_read/load */
#define PSEQ_OPEN_STREAM 0x4u     /* the caller streams through the file: checksums of large
                                     mapped payloads are computed, and pseq_writer_copy copies
                                     them, piecewise, each piece's pages leaving the resident set
                                     afterwards (pseq_reader_drop_pages) */

/* Open a container. Opening reads the header, the footer and the index; it
 * does not touch records. The file is mapped read-only. */
PSEQ_EXPORT pseq_result_t pseq_reader_open(pseq_reader_t **r, const char *path,
                                           const pseq_init_t *init, uint32_t flags);
/* The same over a container already in memory (e.g. received over a
 * network, or a fuzzer's input). `data` is borrowed: it must stay valid and
 * unchanged until pseq_reader_close. */
PSEQ_EXPORT pseq_result_t pseq_reader_open_memory(pseq_reader_t **r, const void *data, size_t size,
                                                  const pseq_init_t *init, uint32_t flags);
PSEQ_EXPORT void pseq_reader_close(pseq_reader_t **r);
PSEQ_EXPORT const char *pseq_reader_message(const pseq_reader_t *r);
PSEQ_EXPORT const char *pseq_reader_path(const pseq_reader_t *r);
PSEQ_EXPORT uint64_t pseq_reader_file_size(const pseq_reader_t *r);
/* Format version of the file (major is always 1 for an open reader). */
PSEQ_EXPORT void pseq_reader_version(const pseq_reader_t *r, uint16_t *major, uint16_t *minor);

/* Records in file order, the index excluded. */
PSEQ_EXPORT size_t pseq_reader_count(const pseq_reader_t *r);
PSEQ_EXPORT pseq_result_t pseq_reader_info(const pseq_reader_t *r, size_t i,
                                           pseq_record_info_t *info);

/* Random access: the first record at or after position `start` (in file
 * order) matching kind (PSEQ_ANY_KIND), camera (PSEQ_ANY_CAMERA) and frame
 * (PSEQ_ANY_FRAME). O(log n) when kind, camera and frame are all given.
 * PSEQ_ERR_NOT_FOUND when none. */
PSEQ_EXPORT pseq_result_t pseq_reader_find(const pseq_reader_t *r, uint16_t kind, uint32_t camera,
                                           int64_t frame, size_t start, size_t *i);
/* The record of `kind` and `camera` with the greatest frame <= `frame` (the
 * last in file order among equals), in O(log n): e.g. the calibration that
 * holds at a frame. No wildcards. PSEQ_ERR_NOT_FOUND when none. */
PSEQ_EXPORT pseq_result_t pseq_reader_find_before(const pseq_reader_t *r, uint16_t kind, uint32_t camera,
                                                  int64_t frame, size_t *i);
/* How many records match (same wildcards). */
PSEQ_EXPORT size_t pseq_reader_count_matching(const pseq_reader_t *r, uint16_t kind,
                                              uint32_t camera, int64_t frame);

/* Decode record i's payload into the caller's buffer of `capacity` bytes
 * (>= info.raw_size), verifying its checksum unless PSEQ_OPEN_NO_VERIFY. */
PSEQ_EXPORT pseq_result_t pseq_reader_read(pseq_reader_t *r, size_t i, void *buffer,
                                           size_t capacity);

/* Zero-copy access to an uncompressed payload: *data points into the mapped
 * file, 64-byte aligned, borrowed until pseq_reader_close. Checksums are not
 * verified (call pseq_reader_check). PSEQ_ERR_UNSUPPORTED if compressed. */
PSEQ_EXPORT pseq_result_t pseq_reader_map(pseq_reader_t *r, size_t i, const void **data,
                                          size_t *size);

/* A payload either mapped in place or decoded into memory the reader owns. */
typedef struct pseq_payload {
    const void *data; /* 64-byte aligned */
    size_t size;
    void *owned;      /* non-NULL when decoded; freed by pseq_payload_release */
} pseq_payload_t;
/* Map record i if uncompressed, else decode it (checksums as for read). */
PSEQ_EXPORT pseq_result_t pseq_reader_load(pseq_reader_t *r, size_t i, pseq_payload_t *p);
PSEQ_EXPORT void pseq_payload_release(pseq_reader_t *r, pseq_payload_t *p);

/* Let record i's mapped pages leave this process's resident memory: they
 * stay in the kernel's page cache and are mapped in again on the next
 * access, so every pointer into the file stays valid. For tools that
 * stream through files larger than memory; the pages the record shares with
 * its neighbours go too (they come back when used). A no-op for readers
 * over memory. */
PSEQ_EXPORT pseq_result_t pseq_reader_drop_pages(pseq_reader_t *r, size_t i);

/* Verify record i's stored checksum (and that it decodes). */
PSEQ_EXPORT pseq_result_t pseq_reader_check(pseq_reader_t *r, size_t i);

/* Copy record i verbatim (stored bytes, no re-compression) into a writer. */
PSEQ_EXPORT pseq_result_t pseq_writer_copy(pseq_writer_t *w, pseq_reader_t *r, size_t i);

/* ========================= Verify and recover =========================== */

/* One problem found while walking a file. */
typedef struct pseq_problem {
    uint64_t offset;      /* where it was found */
    uint16_t kind;        /* kind of the record, 0 if unknown or not a record */
    pseq_result_t code;
    const char *message;  /* borrowed for the duration of the callback */
} pseq_problem_t;
typedef void (*pseq_problem_fn)(void *user, const pseq_problem_t *problem);

typedef struct pseq_verify_report {
    uint64_t records;        /* intact records found by walking */
    uint64_t bad_records;    /* records with a bad header, checksum or payload */
    uint64_t problems;       /* problems reported, all kinds */
    uint64_t unknown_kinds;  /* intact records of kinds this library does not know */
    int has_index;           /* a valid footer and index were found */
} pseq_verify_report_t;

/* Check every byte of a file: header, each record's header and payload
 * checksums, decoding, typed payload layout, padding, index against records,
 * footer. Calls `fn` for each problem (may be NULL). Returns PSEQ_OK when the
 * file is clean, else the code of the first problem. */
PSEQ_EXPORT pseq_result_t pseq_verify(const char *path, const pseq_init_t *init,
                                      pseq_problem_fn fn, void *user, pseq_verify_report_t *report);

typedef struct pseq_recover_report {
    uint64_t kept;           /* intact records copied */
    uint64_t dropped;        /* damaged or incomplete records left out */
    uint64_t dropped_bytes;  /* bytes of the input not carried over */
    uint64_t input_bytes;
} pseq_recover_report_t;

/* Write `out_path` holding every intact record of `in_path`, in order, with a
 * fresh index and footer. `in_path` is never modified. Problems are passed to
 * `fn`. Output appears only when complete. */
PSEQ_EXPORT pseq_result_t pseq_recover(const char *in_path, const char *out_path,
                                       const pseq_init_t *init, const pseq_writer_options_t *options,
                                       pseq_problem_fn fn, void *user, pseq_recover_report_t *report);

/* The digest provenance records name their inputs by (spec/format.md §6.1,
 * key input_digests): "xxh3-128:" and the 32 hex digits of XXH3-128 over the
 * whole file at `path`, into the caller's buffer. PSEQ_ERR_IO if it cannot
 * be read (text is then ""). */
#define PSEQ_FILE_DIGEST_SIZE 48
PSEQ_EXPORT pseq_result_t pseq_file_digest(const char *path, char text[PSEQ_FILE_DIGEST_SIZE]);
/* The value of input_digests for these inputs: one line "DIGEST PATH" each,
 * joined by newlines. *text is malloc'ed (free it with free()); NULL on failure. */
PSEQ_EXPORT pseq_result_t pseq_input_digests(const char *const *paths, size_t count, char **text);

/* XXH3-64 (seed 0) as used by the format, for tests and tools. */
PSEQ_EXPORT uint64_t pseq_hash64(const void *data, size_t size);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_H */
