/* pseq_archive.h — libpseq-archive: an archive of many containers, catalogued
 * in SQLite (`pseq archive`). Containers stay ordinary files under a layout
 * that does not depend on the catalog (spec/archive.md §2), so the catalog can
 * be rebuilt from the files alone; the catalog keeps what was found in each
 * file, its SHA-256 (fixity) and XXH3-128 (provenance matching), its lineage
 * and when it was last scrubbed. Schema: spec/archive.md §3.
 *
 * Conventions are libpseq's (pseq.h): result codes, a message with the
 * values behind the last error (pseq_archive_message), close(&h) accepting
 * NULL. Strings handed to callbacks are borrowed for the callback's duration.
 * A handle is not thread-safe; several processes may use one archive at once
 * (SQLite transactions, a busy timeout).
 */
#ifndef PSEQ_ARCHIVE_H
#define PSEQ_ARCHIVE_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The catalog schema this library reads and writes (spec/archive.md §3.1). */
#define PSEQ_ARCHIVE_SCHEMA 1
/* "pseq" as SQLite's application_id. */
#define PSEQ_ARCHIVE_APPLICATION_ID 0x70736571
/* An entry's id: the first 12 hex digits of its SHA-256. */
#define PSEQ_ARCHIVE_ID_CHARS 12

typedef struct pseq_archive pseq_archive_t;

/* Create an archive in `dir` (created if missing; an existing catalog is
 * PSEQ_ERR_EXISTS, never touched). *a is set even on failure (unless out of
 * memory) so the message can be read. */
PSEQ_EXPORT pseq_result_t pseq_archive_init(pseq_archive_t **a, const char *dir);
/* Open the archive in `dir`. A catalog that is not an SQLite database, is
 * damaged, is not a probeseq catalog (PSEQ_ERR_CORRUPT) or has a newer schema
 * (PSEQ_ERR_VERSION) is refused before anything is written to it; an older
 * schema is migrated when `writable`. */
PSEQ_EXPORT pseq_result_t pseq_archive_open(pseq_archive_t **a, const char *dir, int writable);
PSEQ_EXPORT void pseq_archive_close(pseq_archive_t **a);
/* The message behind the last error; "" if none. Borrowed. */
PSEQ_EXPORT const char *pseq_archive_message(const pseq_archive_t *a);

/* ---- add ---- */
enum {
    PSEQ_ARCHIVE_COPY = 0, /* copy into the layout; the source stays */
    PSEQ_ARCHIVE_MOVE = 1, /* copy, fsync, verify, commit, then unlink the source */
    PSEQ_ARCHIVE_LINK = 2  /* hard link into the layout (same file system only) */
};
typedef struct pseq_archive_added {
    char id[PSEQ_ARCHIVE_ID_CHARS + 1];
    int duplicate;        /* the same SHA-256 was already catalogued: nothing done */
    uint64_t bytes;
    char path[4096];      /* where it lives, relative to the archive folder */
} pseq_archive_added_t;
/* Verify `file` (a damaged container is refused, its message naming the
 * record), place it in the layout by `mode` and catalogue it in one
 * transaction. A kill at any moment leaves the catalog consistent and the
 * file either catalogued or not; the source of a move is unlinked only after
 * the commit. */
PSEQ_EXPORT pseq_result_t pseq_archive_add(pseq_archive_t *a, const char *file, int mode,
                                           pseq_archive_added_t *added);

/* ---- queries ---- */
typedef struct pseq_archive_entry {
    const char *id, *sha256, *xxh3_128;
    const char *location;      /* "local": under the archive folder */
    const char *path;          /* relative to the location's root */
    const char *original_name; /* the file name it was added under */
    const char *added;         /* UTC, ISO 8601 */
    const char *name, *date, *place, *rig, *operator_name; /* session keys, or NULL */
    const char *kind;          /* "raw", "probes", "volume" or "other" */
    const char *made_by;       /* tool of its last provenance record, or NULL */
    const char *axis;          /* "origin=x,y,z direction=x,y,z" of its volume, or NULL */
    const char *last_checked, *last_result; /* scrub; NULL when never scrubbed */
    int64_t size, records, cameras, frames, probes;
    int64_t time_first_us, time_last_us; /* span of its frames; 0 when none */
    int64_t probe_width, probe_height;
    int64_t volume_slices, volume_width, volume_height;
    double path_length_m;      /* along the tracked path; 0 without tracking */
} pseq_archive_entry_t;

/* A filter; NULL members match everything. Dates compare as text against the
 * day of the session's `date` key (its "YYYY-MM-DD" when it is ISO 8601;
 * sessions without such a date match no date filter). */
typedef struct pseq_archive_query {
    const char *place;        /* exact */
    const char *after;        /* day >= after */
    const char *before;       /* day < before */
    const char *rig;          /* exact */
    const char *kind;         /* "raw", "probes", "volume" */
    const char *derived_from; /* an id: entries made from it, directly or not */
} pseq_archive_query_t;

/* 0 to go on, non-zero to stop (returned as PSEQ_OK). */
typedef int (*pseq_archive_entry_fn)(void *user, const pseq_archive_entry_t *e);
PSEQ_EXPORT pseq_result_t pseq_archive_find(pseq_archive_t *a, const pseq_archive_query_t *q,
                                            pseq_archive_entry_fn fn, void *user);
/* SQLite's plan for that query, one line per step. */
typedef void (*pseq_archive_line_fn)(void *user, const char *line);
PSEQ_EXPORT pseq_result_t pseq_archive_explain(pseq_archive_t *a, const pseq_archive_query_t *q,
                                               pseq_archive_line_fn fn, void *user);

/* One entry by id or a unique prefix of it (at least 6 hex digits):
 * PSEQ_ERR_NOT_FOUND, or PSEQ_ERR_INVALID_ARGUMENT when ambiguous. */
PSEQ_EXPORT pseq_result_t pseq_archive_get(pseq_archive_t *a, const char *id, pseq_archive_entry_fn fn,
                                           void *user);
/* Its lineage: each ancestor (depth < 0: −1 its inputs, −2 theirs...) and
 * descendant (depth > 0), with the tool that made the later of the two.
 * An input that is not in the archive comes with e NULL and its name. */
typedef void (*pseq_archive_lineage_fn)(void *user, int depth, const char *how, const char *input_name,
                                        const pseq_archive_entry_t *e);
PSEQ_EXPORT pseq_result_t pseq_archive_lineage(pseq_archive_t *a, const char *id, pseq_archive_lineage_fn fn,
                                               void *user);
/* Its session keys and cameras, as text lines ("key=value", "camera N ..."). */
PSEQ_EXPORT pseq_result_t pseq_archive_details(pseq_archive_t *a, const char *id, pseq_archive_line_fn fn,
                                               void *user);
/* The file of an entry: a malloc'ed absolute-or-archive-relative path (free it). */
PSEQ_EXPORT pseq_result_t pseq_archive_resolve(pseq_archive_t *a, const char *id, char **path);

/* ---- scrub ---- */
typedef struct pseq_archive_damage {
    const char *id;
    const char *file;    /* the file's path */
    uint64_t offset;     /* of the damaged record; UINT64_MAX for the whole file */
    const char *kind;    /* the record's kind, or "file" */
    const char *problem;
} pseq_archive_damage_t;
typedef struct pseq_archive_scrub_options {
    double max_rate_mb_s; /* 0: unlimited */
    int resume;           /* go on from where the last unfinished scrub stopped */
    void (*progress)(void *user, uint64_t bytes_done, uint64_t bytes_total, double seconds);
    void (*damage)(void *user, const pseq_archive_damage_t *d);
    void *user;
} pseq_archive_scrub_options_t;
typedef struct pseq_archive_scrub_report {
    uint64_t files, bytes, damaged_files, damaged_records, missing;
    int resumed;
} pseq_archive_scrub_report_t;
/* Re-read every file (a resumed run: those not checked yet), check every
 * record's hash against the catalog and the file's SHA-256, and record what
 * was found. Nothing is repaired. PSEQ_ERR_CHECKSUM when damage was found. */
PSEQ_EXPORT pseq_result_t pseq_archive_scrub(pseq_archive_t *a, const pseq_archive_scrub_options_t *o,
                                             pseq_archive_scrub_report_t *report);

/* ---- export ---- */
/* Write a BagIt 1.0 bag at `out` (which must not exist) holding the entries'
 * files, re-checked against their SHA-256 while copied. Appears only when complete. */
PSEQ_EXPORT pseq_result_t pseq_archive_export_bagit(pseq_archive_t *a, const char *const *ids, size_t count,
                                                    const char *out);

/* ---- rebuild ---- */
typedef struct pseq_archive_rebuild_report {
    uint64_t files, skipped;
    char kept_old[4096]; /* where the previous catalog was kept, "" if there was none */
} pseq_archive_rebuild_report_t;
/* Recreate the catalog from the files of the layout alone. A previous
 * catalog is kept beside it (renamed), never overwritten. */
PSEQ_EXPORT pseq_result_t pseq_archive_rebuild(pseq_archive_t **a, const char *dir,
                                               pseq_archive_rebuild_report_t *report);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_ARCHIVE_H */
