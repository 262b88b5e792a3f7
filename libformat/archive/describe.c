/* describe.c — what the catalog records about one container, read through
 * libpseq's public API: session keys, cameras, frame count and time span,
 * tracked path length, probe and volume sizes and axis, every record's offset,
 * kind and XXH3 hash, and the provenance chain with its lineage links
 * (spec/archive.md §3, provenance keys spec/format.md §6.1). */
#include <libgen.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "archive_internal.h"
#include "pseq_records.h"

typedef struct facts {
    int64_t cameras, raw_frames, probes, time_first, time_last;
    int64_t probe_width, probe_height, volume_slices, volume_width, volume_height;
    double path_length_m, last_position[3];
    int have_position, have_time;
    char axis[256];
    const char *kind;
} facts_t;

static pseq_result_t prepare(pseq_archive_t *a, const char *sql, sqlite3_stmt **st)
{
    return sqlite3_prepare_v2(a->db, sql, -1, st, NULL) == SQLITE_OK ? PSEQ_OK : archive_sql_fail(a, "prepare");
}

static pseq_result_t step_done(pseq_archive_t *a, sqlite3_stmt *st)
{
    int rc = sqlite3_step(st);
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    return rc == SQLITE_DONE ? PSEQ_OK : archive_sql_fail(a, "insert");
}

static void bind_text(sqlite3_stmt *st, int i, const char *s)
{
    if (s)
        sqlite3_bind_text(st, i, s, -1, SQLITE_TRANSIENT);
    else
        sqlite3_bind_null(st, i);
}

static void note_time(facts_t *f, int64_t t)
{
    if (!f->have_time || t < f->time_first)
        f->time_first = t;
    if (!f->have_time || t > f->time_last)
        f->time_last = t;
    f->have_time = 1;
}

/* The tracked path's length: the sum of the distances between consecutive
 * samples, over the tracking records in file order. */
static void add_tracking(facts_t *f, const pseq_tracking_t *t)
{
    for (size_t s = 0; s < t->count; s++) {
        const double *p = t->samples[s].position;
        if (f->have_position)
            f->path_length_m += sqrt((p[0] - f->last_position[0]) * (p[0] - f->last_position[0]) +
                                     (p[1] - f->last_position[1]) * (p[1] - f->last_position[1]) +
                                     (p[2] - f->last_position[2]) * (p[2] - f->last_position[2]));
        memcpy(f->last_position, p, sizeof f->last_position);
        f->have_position = 1;
    }
}

static void add_volume(facts_t *f, const pseq_volume_t *v)
{
    f->volume_slices = v->count;
    f->volume_width = v->width;
    f->volume_height = v->height;
    snprintf(f->axis, sizeof f->axis, "origin=%.9g,%.9g,%.9g direction=%.9g,%.9g,%.9g", v->axis_origin[0],
             v->axis_origin[1], v->axis_origin[2], v->axis_direction[0], v->axis_direction[1], v->axis_direction[2]);
}

/* The tracked path, or the first volume's sizes and axis. */
static pseq_result_t add_payload(facts_t *f, uint16_t kind, const pseq_payload_t *p)
{
    pseq_tracking_t t;
    pseq_volume_t v;
    pseq_volume_coded_t coded;
    pseq_result_t rc;
    if (kind == PSEQ_KIND_TRACKING) {
        if (!(rc = pseq_parse_tracking(p, &t)))
            add_tracking(f, &t);
    } else if (kind == PSEQ_KIND_VOLUME) {
        if (!(rc = pseq_parse_volume(p, &v)))
            add_volume(f, &v);
    } else if (!(rc = pseq_parse_volume_coded(p, &coded))) {
        add_volume(f, &coded.volume);
    }
    return rc;
}

/* The name an input is matched by when it carries no digest: its base name. */
static void base_name(const char *path, char *out, size_t size)
{
    const char *slash = strrchr(path, '/');
    snprintf(out, size, "%s", slash ? slash + 1 : path);
}

/* Lineage rows of the file's last provenance record: its inputs, each by
 * digest (revision 2, "input_digests": "xxh3-128:HEX NAME" lines) or, in older
 * files, by the names in "inputs" ("NAME" or "NAME (N bytes)"). */
static pseq_result_t add_lineage(pseq_archive_t *a, const char *id, const pseq_kv_list_t *kv)
{
    const char *tool = pseq_kv_get(kv, "tool"), *digests = pseq_kv_get(kv, "input_digests");
    const char *inputs = pseq_kv_get(kv, "inputs");
    sqlite3_stmt *st = NULL;
    pseq_result_t rc = prepare(a,
                               "INSERT INTO lineage (child_id, parent_id, input_name, input_digest, tool, matched_by) "
                               "VALUES (?1, (SELECT id FROM files WHERE CASE WHEN ?3 IS NOT NULL THEN xxh3_128 = ?3 "
                               "ELSE original_name = ?2 END AND id <> ?1 ORDER BY added LIMIT 1), ?2, ?3, ?4, "
                               "CASE WHEN ?3 IS NOT NULL THEN 'digest' ELSE 'name' END)",
                               &st);
    char *copy = strdup(digests ? digests : inputs ? inputs : "");
    if (!copy)
        rc = rc ? rc : archive_report(a, PSEQ_ERR_OUT_OF_MEMORY, "out of memory");
    for (char *save = NULL, *line = copy ? strtok_r(copy, "\n", &save) : NULL; !rc && line;
         line = strtok_r(NULL, "\n", &save)) {
        char name[1024], digest[64] = "";
        if (digests) {
            char *space = strchr(line, ' ');
            if (strncmp(line, "xxh3-128:", 9) != 0 || !space || space - line - 9 != 32)
                continue; /* an algorithm this version does not know: no link */
            memcpy(digest, line + 9, 32);
            digest[32] = 0;
            base_name(space + 1, name, sizeof name);
        } else {
            char *paren = strstr(line, " (");
            if (paren)
                *paren = 0;
            base_name(line, name, sizeof name);
        }
        if (!*name)
            continue;
        sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(st, 2, name, -1, SQLITE_TRANSIENT);
        bind_text(st, 3, *digest ? digest : NULL);
        bind_text(st, 4, tool);
        rc = step_done(a, st);
    }
    free(copy);
    sqlite3_finalize(st);
    return rc;
}

static pseq_result_t add_provenance(pseq_archive_t *a, sqlite3_stmt *st, const char *id, int ordinal,
                                    const pseq_kv_list_t *kv)
{
    sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
    sqlite3_bind_int(st, 2, ordinal);
    bind_text(st, 3, pseq_kv_get(kv, "tool"));
    bind_text(st, 4, pseq_kv_get(kv, "command"));
    bind_text(st, 5, pseq_kv_get(kv, "inputs"));
    bind_text(st, 6, pseq_kv_get(kv, "input_digests"));
    bind_text(st, 7, pseq_kv_get(kv, "time"));
    return step_done(a, st);
}

static pseq_result_t add_session(pseq_archive_t *a, sqlite3_stmt *st, const char *id, int *ordinal,
                                 const pseq_kv_list_t *kv)
{
    pseq_result_t rc = PSEQ_OK;
    for (size_t k = 0; !rc && k < kv->count; k++) {
        sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
        sqlite3_bind_int(st, 2, (*ordinal)++);
        sqlite3_bind_text(st, 3, kv->items[k].key, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(st, 4, kv->items[k].value, -1, SQLITE_TRANSIENT);
        rc = step_done(a, st);
    }
    return rc;
}

static pseq_result_t add_record(pseq_archive_t *a, sqlite3_stmt *st, const char *id, size_t i,
                                const pseq_record_info_t *info)
{
    char hash[17];
    snprintf(hash, sizeof hash, "%016llx", (unsigned long long)info->payload_hash);
    sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
    sqlite3_bind_int64(st, 2, (sqlite3_int64)i);
    sqlite3_bind_int64(st, 3, (sqlite3_int64)info->offset);
    sqlite3_bind_int(st, 4, info->kind);
    if (info->camera != PSEQ_NO_CAMERA)
        sqlite3_bind_int64(st, 5, info->camera);
    if (info->frame != PSEQ_NO_FRAME)
        sqlite3_bind_int64(st, 6, info->frame);
    sqlite3_bind_int64(st, 7, (sqlite3_int64)info->stored_size);
    sqlite3_bind_text(st, 8, hash, -1, SQLITE_TRANSIENT);
    return step_done(a, st);
}

/* Session keys and the last provenance record of the file, kept for the files row. */
typedef struct keys {
    char *name, *date, *place, *rig, *operator_name, *made_by;
} keys_t;

static void keys_free(keys_t *k)
{
    free(k->name), free(k->date), free(k->place), free(k->rig), free(k->operator_name), free(k->made_by);
}

static char *dup_or_null(const char *s)
{
    return s ? strdup(s) : NULL;
}

static pseq_result_t walk(pseq_archive_t *a, pseq_reader_t *r, const char *path, const char *id, facts_t *f,
                          keys_t *keys)
{
    sqlite3_stmt *rec = NULL, *ses = NULL, *cam = NULL, *prov = NULL;
    pseq_result_t rc = prepare(a, "INSERT INTO records VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)", &rec);
    if (!rc)
        rc = prepare(a, "INSERT INTO session_keys VALUES (?1, ?2, ?3, ?4)", &ses);
    if (!rc)
        rc = prepare(a, "INSERT OR REPLACE INTO cameras VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)", &cam);
    if (!rc)
        rc = prepare(a, "INSERT INTO provenance VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)", &prov);
    int session_ordinal = 0, provenance_ordinal = 0;
    size_t last_provenance = SIZE_MAX;
    for (size_t i = 0; !rc && i < pseq_reader_count(r); i++) {
        pseq_record_info_t info;
        if ((rc = pseq_reader_info(r, i, &info)) || (rc = add_record(a, rec, id, i, &info)))
            break;
        pseq_payload_t p = { 0 };
        pseq_kv_list_t kv = { 0 };
        pseq_camera_t c;
        switch (info.kind) {
        case PSEQ_KIND_SESSION:
            if (!(rc = pseq_read_kv(r, i, &kv))) {
                if (!keys->name && !keys->date && !keys->place) {
                    keys->name = dup_or_null(pseq_kv_get(&kv, "name"));
                    keys->date = dup_or_null(pseq_kv_get(&kv, "date"));
                    keys->place = dup_or_null(pseq_kv_get(&kv, "place"));
                    keys->rig = dup_or_null(pseq_kv_get(&kv, "rig"));
                    keys->operator_name = dup_or_null(pseq_kv_get(&kv, "operator"));
                }
                rc = add_session(a, ses, id, &session_ordinal, &kv);
            }
            pseq_kv_list_free(r, &kv);
            break;
        case PSEQ_KIND_PROVENANCE:
            if (!(rc = pseq_read_kv(r, i, &kv)))
                rc = add_provenance(a, prov, id, provenance_ordinal++, &kv);
            pseq_kv_list_free(r, &kv);
            last_provenance = i;
            break;
        case PSEQ_KIND_CAMERA:
            if (!(rc = pseq_read_camera(r, i, &c))) {
                f->cameras++;
                sqlite3_bind_text(cam, 1, id, -1, SQLITE_TRANSIENT);
                sqlite3_bind_int64(cam, 2, c.id);
                sqlite3_bind_int(cam, 3, (int)c.band);
                sqlite3_bind_int(cam, 4, (int)c.width);
                sqlite3_bind_int(cam, 5, (int)c.height);
                sqlite3_bind_int(cam, 6, (int)c.bit_depth);
                sqlite3_bind_text(cam, 7, c.name, -1, SQLITE_TRANSIENT);
                rc = step_done(a, cam);
            }
            break;
        case PSEQ_KIND_RAW_FRAME:
            f->raw_frames++;
            note_time(f, info.time_us);
            break;
        case PSEQ_KIND_PROBE:
            note_time(f, info.time_us);
            if (f->probes++ == 0 && !(rc = pseq_reader_load(r, i, &p))) {
                pseq_probe_t probe;
                if (!(rc = pseq_parse_probe(&p, &probe)))
                    f->probe_width = probe.width, f->probe_height = probe.height;
            }
            break;
        case PSEQ_KIND_TRACKING:
        case PSEQ_KIND_VOLUME:
        case PSEQ_KIND_VOLUME_CODED:
            if ((info.kind == PSEQ_KIND_TRACKING || !f->volume_slices) && !(rc = pseq_reader_load(r, i, &p)))
                rc = add_payload(f, info.kind, &p);
            break;
        }
        pseq_payload_release(r, &p);
        if (rc && !*a->message)
            archive_report(a, rc, "%s: record %zu (%s): %s", path, i, pseq_kind_name(info.kind) ? pseq_kind_name(info.kind) : "?",
                           *pseq_reader_message(r) ? pseq_reader_message(r) : pseq_strerror(rc));
    }
    if (!rc && last_provenance != SIZE_MAX) {
        pseq_kv_list_t kv = { 0 };
        if (!(rc = pseq_read_kv(r, last_provenance, &kv))) {
            keys->made_by = dup_or_null(pseq_kv_get(&kv, "tool"));
            rc = add_lineage(a, id, &kv);
        }
        pseq_kv_list_free(r, &kv);
    }
    sqlite3_finalize(rec), sqlite3_finalize(ses), sqlite3_finalize(cam), sqlite3_finalize(prov);
    f->kind = f->volume_slices ? "volume" : f->probes ? "probes" : f->raw_frames ? "raw" : "other";
    return rc;
}

pseq_result_t archive_catalogue(pseq_archive_t *a, const char *relative, const char *original_name,
                                const char *added, const char *sha256, const char *xxh3_128, uint64_t size)
{
    char path[4096], id[PSEQ_ARCHIVE_ID_CHARS + 1];
    if (archive_path(a, relative, path, sizeof path))
        return archive_report(a, PSEQ_ERR_INVALID_ARGUMENT, "%s: path too long", relative);
    snprintf(id, sizeof id, "%.*s", PSEQ_ARCHIVE_ID_CHARS, sha256);
    a->message[0] = 0;
    pseq_reader_t *r = NULL;
    pseq_result_t rc = pseq_reader_open(&r, path, NULL, 0);
    if (rc) {
        archive_report(a, rc, "%s: %s", path, *pseq_reader_message(r) ? pseq_reader_message(r) : pseq_strerror(rc));
        pseq_reader_close(&r);
        return rc;
    }
    /* The files row first: the other tables refer to it. Its facts follow. */
    sqlite3_stmt *st = NULL;
    rc = prepare(a,
                 "INSERT INTO files (id, sha256, xxh3_128, path, original_name, added, kind, size, records, cameras, "
                 "frames, probes, time_first_us, time_last_us, probe_width, probe_height, volume_slices, "
                 "volume_width, volume_height, path_length_m) VALUES (?1, ?2, ?3, ?4, ?5, ?6, 'other', ?7, ?8, "
                 "0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0)",
                 &st);
    if (!rc) {
        sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(st, 2, sha256, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(st, 3, xxh3_128, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(st, 4, relative, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(st, 5, original_name, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(st, 6, added, -1, SQLITE_TRANSIENT);
        sqlite3_bind_int64(st, 7, (sqlite3_int64)size);
        sqlite3_bind_int64(st, 8, (sqlite3_int64)pseq_reader_count(r));
        rc = step_done(a, st);
    }
    sqlite3_finalize(st);
    st = NULL;
    facts_t f = { 0 };
    keys_t k = { 0 };
    if (!rc)
        rc = walk(a, r, path, id, &f, &k);
    pseq_reader_close(&r);
    if (!rc)
        rc = prepare(a,
                     "UPDATE files SET name = ?2, date = ?3, day = nullif(?21, ''), place = ?4, rig = ?5, operator = ?6, kind = ?7, "
                     "made_by = ?8, axis = ?9, cameras = ?10, frames = ?11, probes = ?12, time_first_us = ?13, "
                     "time_last_us = ?14, probe_width = ?15, probe_height = ?16, volume_slices = ?17, "
                     "volume_width = ?18, volume_height = ?19, path_length_m = ?20 WHERE id = ?1",
                     &st);
    if (!rc) {
        int64_t frames = f.raw_frames ? f.raw_frames / (f.cameras ? f.cameras : 1) : f.probes;
        sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
        bind_text(st, 2, k.name), bind_text(st, 3, k.date), bind_text(st, 4, k.place);
        bind_text(st, 5, k.rig), bind_text(st, 6, k.operator_name), bind_text(st, 7, f.kind);
        bind_text(st, 8, k.made_by), bind_text(st, 9, *f.axis ? f.axis : NULL);
        int64_t n[] = { f.cameras, frames, f.probes, f.time_first, f.time_last, f.probe_width, f.probe_height,
                        f.volume_slices, f.volume_width, f.volume_height };
        for (int i = 0; i < 10; i++)
            sqlite3_bind_int64(st, 10 + i, n[i]);
        sqlite3_bind_double(st, 20, f.path_length_m);
        char day[11];
        archive_session_day(k.date, day);
        sqlite3_bind_text(st, 21, day, -1, SQLITE_TRANSIENT);
        rc = step_done(a, st);
    }
    sqlite3_finalize(st);
    keys_free(&k);
    /* Files added earlier that name this one as their input, and waited for it. */
    if (!rc && !(rc = prepare(a,
                              "UPDATE lineage SET parent_id = ?1 WHERE parent_id IS NULL AND child_id <> ?1 AND "
                              "(input_digest = ?2 OR (input_digest IS NULL AND input_name = ?3))",
                              &st))) {
        sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(st, 2, xxh3_128, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(st, 3, original_name, -1, SQLITE_TRANSIENT);
        rc = step_done(a, st);
        sqlite3_finalize(st);
    }
    return rc;
}

void archive_session_day(const char *date, char day[11])
{
    int ok = date && strlen(date) >= 10 && date[4] == '-' && date[7] == '-';
    for (int i = 0; ok && i < 10; i++)
        ok = i == 4 || i == 7 || (date[i] >= '0' && date[i] <= '9');
    snprintf(day, 11, "%.10s", ok ? date : "");
}

/* spec/archive.md §2: files/<YYYY-MM-DD of the session date, or "undated">/
 * <the original name's stem, in [A-Za-z0-9._-]>-<id>.pseq */
int archive_layout_path(const char *date, const char *original_name, const char *sha256, char *out, size_t size)
{
    char day[11], stem[200];
    archive_session_day(date, day);
    if (!*day)
        snprintf(day, sizeof day, "undated");
    char name[256];
    base_name(original_name, name, sizeof name);
    char *dot = strrchr(name, '.');
    if (dot && dot != name && strcmp(dot, ".pseq") == 0)
        *dot = 0;
    size_t n = 0;
    for (const char *s = name; *s && n + 1 < sizeof stem; s++)
        stem[n++] = (*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') ||
                            *s == '.' || *s == '_' || *s == '-'
                        ? *s
                        : '_';
    stem[n] = 0;
    int k = snprintf(out, size, "%s/%s/%s-%.*s.pseq", ARCHIVE_FILES, day, n ? stem : "session",
                     PSEQ_ARCHIVE_ID_CHARS, sha256);
    return k < 0 || (size_t)k >= size ? -1 : 0;
}
