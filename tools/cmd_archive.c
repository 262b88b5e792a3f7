/* cmd_archive.c — `pseq archive`: the command over libpseq-archive
 * (libformat/archive/pseq_archive.h): argument parsing and printing only.
 * The catalog's schema and the layout: spec/archive.md. */
#include <getopt.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "libformat/archive/pseq_archive.h"

static const char usage[] =
    "usage: pseq archive init DIR\n"
    "       pseq archive add DIR FILE... [--copy|--move|--link]\n"
    "       pseq archive ls DIR [--json]\n"
    "       pseq archive find DIR [--place P] [--after DATE] [--before DATE] [--rig R]\n"
    "                             [--kind raw|probes|volume] [--derived-from ID] [--json] [--explain]\n"
    "       pseq archive show DIR ID [--json]\n"
    "       pseq archive scrub DIR [--max-rate MB/s] [--resume]\n"
    "       pseq archive export DIR ID... --bagit OUT\n"
    "       pseq archive rebuild DIR\n"
    "\n"
    "An archive is a folder: catalog.sqlite (SQLite, WAL) and the containers under\n"
    "files/<session date>/<name>-<id>.pseq, a layout readable without the catalog.\n"
    "An entry's ID is the first 12 hex digits of its SHA-256; any unique prefix of\n"
    "6 or more digits will do.\n"
    "\n"
    "  init     create the archive folder and its catalog\n"
    "  add      verify each container (a damaged one is refused, naming the record),\n"
    "           place it in the layout and catalogue it in one transaction: session\n"
    "           keys, cameras, frames and time span, path length and axis, probe and\n"
    "           volume sizes, provenance and lineage, each record's offset, kind and\n"
    "           XXH3, the file's SHA-256. A file already there (same SHA-256) is\n"
    "           named and left alone.\n"
    "             --copy   copy it in (default); --move: copy, fsync, verify, commit,\n"
    "             then remove the source; --link: a hard link (same file system only)\n"
    "  ls, find list entries, oldest session first; filters use the catalog's indexes\n"
    "             --place P, --rig R      exact session place / rig\n"
    "             --after D, --before D   session date >= D, < D (ISO 8601)\n"
    "             --kind K                raw, probes or volume\n"
    "             --derived-from ID       made from ID, directly or not\n"
    "             --json                  an array of objects\n"
    "             --explain               print SQLite's query plan instead\n"
    "  show     one entry with its session keys, cameras, provenance, lineage (raw\n"
    "           session -> assembled -> converted copies) and scrub findings\n"
    "  scrub    re-read every file: each record against its hash and the catalog's,\n"
    "           and the file's SHA-256; records when each was checked and what was\n"
    "           found, lists damage with the command that recovers what is left, and\n"
    "           repairs nothing. Exits 1 when damage was found.\n"
    "             --max-rate MB/s   read at most this fast\n"
    "             --resume          go on from where an interrupted scrub stopped\n"
    "  export   a BagIt bag at OUT (data/, manifest-sha256.txt, bag-info.txt with the\n"
    "           session keys): check it with 'cd OUT && sha256sum -c manifest-sha256.txt'\n"
    "  rebuild  recreate the catalog from the files alone (the old one is kept\n"
    "           aside as catalog.sqlite.old-TIME)\n";

enum { OPT_COPY = 256, OPT_MOVE, OPT_LINK, OPT_JSON, OPT_EXPLAIN, OPT_PLACE, OPT_AFTER, OPT_BEFORE, OPT_RIG,
       OPT_KIND, OPT_DERIVED, OPT_MAX_RATE, OPT_RESUME, OPT_BAGIT, OPT_HELP };

static const struct option options[] = {
    { "copy", no_argument, NULL, OPT_COPY },         { "move", no_argument, NULL, OPT_MOVE },
    { "link", no_argument, NULL, OPT_LINK },         { "json", no_argument, NULL, OPT_JSON },
    { "explain", no_argument, NULL, OPT_EXPLAIN },   { "place", required_argument, NULL, OPT_PLACE },
    { "after", required_argument, NULL, OPT_AFTER }, { "before", required_argument, NULL, OPT_BEFORE },
    { "rig", required_argument, NULL, OPT_RIG },     { "kind", required_argument, NULL, OPT_KIND },
    { "derived-from", required_argument, NULL, OPT_DERIVED },
    { "max-rate", required_argument, NULL, OPT_MAX_RATE },
    { "resume", no_argument, NULL, OPT_RESUME },     { "bagit", required_argument, NULL, OPT_BAGIT },
    { "help", no_argument, NULL, OPT_HELP },         { NULL, 0, NULL, 0 },
};

typedef struct args {
    const char *sub;
    char **rest; /* DIR and the operands after it */
    int rest_count;
    int mode, json, explain, resume, mode_count, help;
    double max_rate;
    const char *bagit;
    pseq_archive_query_t query;
} args_t;

/* Which options each subcommand takes. */
static int allowed(const char *sub, int opt)
{
    switch (opt) {
    case OPT_COPY: case OPT_MOVE: case OPT_LINK: return strcmp(sub, "add") == 0;
    case OPT_JSON: return !strcmp(sub, "ls") || !strcmp(sub, "find") || !strcmp(sub, "show");
    case OPT_EXPLAIN: case OPT_PLACE: case OPT_AFTER: case OPT_BEFORE: case OPT_RIG: case OPT_KIND:
    case OPT_DERIVED: return !strcmp(sub, "find") || !strcmp(sub, "ls");
    case OPT_MAX_RATE: case OPT_RESUME: return strcmp(sub, "scrub") == 0;
    case OPT_BAGIT: return strcmp(sub, "export") == 0;
    }
    return 0;
}

static int parse(int argc, char **argv, args_t *a)
{
    opterr = 0;
    optind = 2;
    int c;
    while ((c = getopt_long(argc, argv, "", options, NULL)) != -1) {
        if (c == '?' && optopt)
            return cli_usage_error("unknown option '-%c'", optopt);
        if (c == '?')
            return cli_usage_error("unknown option '%s'", argv[optind - 1]);
        if (c == ':' || (c != OPT_HELP && !allowed(a->sub, c)))
            return cli_usage_error("'%s' does not take %s", a->sub, argv[optind - 1]);
        switch (c) {
        case OPT_HELP: a->help = 1; return CLI_OK;
        case OPT_COPY: a->mode = PSEQ_ARCHIVE_COPY, a->mode_count++; break;
        case OPT_MOVE: a->mode = PSEQ_ARCHIVE_MOVE, a->mode_count++; break;
        case OPT_LINK: a->mode = PSEQ_ARCHIVE_LINK, a->mode_count++; break;
        case OPT_JSON: a->json = 1; break;
        case OPT_EXPLAIN: a->explain = 1; break;
        case OPT_PLACE: a->query.place = optarg; break;
        case OPT_AFTER: a->query.after = optarg; break;
        case OPT_BEFORE: a->query.before = optarg; break;
        case OPT_RIG: a->query.rig = optarg; break;
        case OPT_DERIVED: a->query.derived_from = optarg; break;
        case OPT_RESUME: a->resume = 1; break;
        case OPT_BAGIT: a->bagit = optarg; break;
        case OPT_KIND:
            if (strcmp(optarg, "raw") && strcmp(optarg, "probes") && strcmp(optarg, "volume"))
                return cli_usage_error("--kind: '%s' is not raw, probes or volume", optarg);
            a->query.kind = optarg;
            break;
        case OPT_MAX_RATE:
            if (cli_parse_double(optarg, "--max-rate", 1e-3, 1e9, &a->max_rate))
                return CLI_USAGE;
            break;
        }
    }
    if (a->mode_count > 1)
        return cli_usage_error("give one of --copy, --move, --link");
    a->rest = argv + optind;
    a->rest_count = argc - optind;
    if (a->rest_count < 1)
        return cli_usage_error("no archive folder given");
    return CLI_OK;
}

static int fail(const pseq_archive_t *ar, pseq_result_t rc)
{
    cli_error("%s", *pseq_archive_message(ar) ? pseq_archive_message(ar) : pseq_strerror(rc));
    return CLI_FAILED;
}

/* ---- printing entries ---- */

static json_t *entry_json(const pseq_archive_entry_t *e)
{
    json_t *o = json_object();
    const char *keys[] = { "id", "sha256", "xxh3_128", "location", "path", "original_name", "added", "name",
                           "date", "place", "rig", "operator", "kind", "made_by", "axis", "last_checked",
                           "last_result" };
    const char *values[] = { e->id, e->sha256, e->xxh3_128, e->location, e->path, e->original_name,
                             e->added, e->name, e->date, e->place, e->rig, e->operator_name, e->kind,
                             e->made_by, e->axis, e->last_checked, e->last_result };
    for (size_t i = 0; i < sizeof keys / sizeof *keys; i++)
        json_object_set_new(o, keys[i], values[i] ? json_string(values[i]) : json_null());
    const char *nkeys[] = { "size", "records", "cameras", "frames", "probes", "time_first_us", "time_last_us",
                            "probe_width", "probe_height", "volume_slices", "volume_width", "volume_height" };
    int64_t nvalues[] = { e->size, e->records, e->cameras, e->frames, e->probes, e->time_first_us,
                          e->time_last_us, e->probe_width, e->probe_height, e->volume_slices, e->volume_width,
                          e->volume_height };
    for (size_t i = 0; i < sizeof nkeys / sizeof *nkeys; i++)
        json_object_set_new(o, nkeys[i], json_integer(nvalues[i]));
    json_object_set_new(o, "path_length_m", json_real(e->path_length_m));
    return o;
}

static const char *or_dash(const char *s)
{
    return s && *s ? s : "-";
}

static int print_row(void *user, const pseq_archive_entry_t *e)
{
    json_t *array = user;
    if (array)
        json_array_append_new(array, entry_json(e));
    else
        printf("%s  %-10.10s  %-20.20s  %-20.20s  %-7s %6lld frames %12lld bytes  %s\n", e->id, or_dash(e->date),
               or_dash(e->place), or_dash(e->rig), e->kind, (long long)e->frames, (long long)e->size,
               e->original_name);
    return 0;
}

static void print_line(void *user, const char *line)
{
    (void)user;
    printf("%s\n", line);
}

static int print_json(json_t *j)
{
    int rc = json_dumpf(j, stdout, JSON_INDENT(2)) ? CLI_FAILED : CLI_OK;
    fputc('\n', stdout);
    json_decref(j);
    return rc;
}

static int do_find(pseq_archive_t *ar, const args_t *a)
{
    if (a->rest_count != 1)
        return cli_usage_error("'%s' takes one archive folder", a->sub);
    if (a->explain) {
        pseq_result_t rc = pseq_archive_explain(ar, &a->query, print_line, NULL);
        return rc ? fail(ar, rc) : CLI_OK;
    }
    json_t *array = a->json ? json_array() : NULL;
    pseq_result_t rc = pseq_archive_find(ar, &a->query, print_row, array);
    if (rc) {
        json_decref(array);
        return fail(ar, rc);
    }
    return array ? print_json(array) : CLI_OK;
}

/* ---- show ---- */

typedef struct shown {
    json_t *entry, *lines, *lineage;
} shown_t;

static int show_entry(void *user, const pseq_archive_entry_t *e)
{
    shown_t *s = user;
    if (s->entry) {
        json_t *o = entry_json(e);
        json_object_update(s->entry, o);
        json_decref(o);
        return 0;
    }
    printf("id            %s\nsha256        %s\nxxh3-128      %s\nfile          %s (%s)\noriginal name %s\n"
           "added         %s\nkind          %s, %lld records, %lld bytes\n"
           "session       name %s, date %s, place %s, rig %s, operator %s\n"
           "frames        %lld from %lld cameras, time %lld..%lld us\n"
           "path          %.6g m tracked%s%s\n"
           "probes        %lld of %lldx%lld\nvolume        %lld slices of %lldx%lld\n"
           "made by       %s\nlast scrub    %s: %s\n",
           e->id, e->sha256, e->xxh3_128, e->path, e->location, e->original_name, e->added, e->kind,
           (long long)e->records, (long long)e->size, or_dash(e->name), or_dash(e->date), or_dash(e->place),
           or_dash(e->rig), or_dash(e->operator_name), (long long)e->frames, (long long)e->cameras,
           (long long)e->time_first_us, (long long)e->time_last_us, e->path_length_m, e->axis ? ", axis " : "",
           e->axis ? e->axis : "", (long long)e->probes, (long long)e->probe_width, (long long)e->probe_height,
           (long long)e->volume_slices, (long long)e->volume_width, (long long)e->volume_height,
           or_dash(e->made_by), or_dash(e->last_checked), or_dash(e->last_result));
    return 0;
}

static void show_detail(void *user, const char *line)
{
    shown_t *s = user;
    if (s->lines)
        json_array_append_new(s->lines, json_string(line));
    else
        printf("  %s\n", line);
}

static void show_lineage(void *user, int depth, const char *how, const char *input_name,
                         const pseq_archive_entry_t *e)
{
    shown_t *s = user;
    if (s->lineage) {
        json_t *o = json_object();
        json_object_set_new(o, "depth", json_integer(depth));
        json_object_set_new(o, "how", json_string(how));
        json_object_set_new(o, "input_name", json_string(input_name ? input_name : ""));
        json_object_set_new(o, "id", e ? json_string(e->id) : json_null());
        json_array_append_new(s->lineage, o);
        return;
    }
    printf("  %s %d: %s %s, %s\n", depth < 0 ? "made from" : "made into", depth < 0 ? -depth : depth,
           e ? e->id : "(not in the archive)", e ? e->original_name : or_dash(input_name), how);
}

static int do_show(pseq_archive_t *ar, const args_t *a)
{
    if (a->rest_count != 2)
        return cli_usage_error("'show' takes the archive folder and one ID");
    const char *id = a->rest[1];
    shown_t s = { 0 };
    if (a->json)
        s.entry = json_object(), s.lines = json_array(), s.lineage = json_array();
    pseq_result_t rc = pseq_archive_get(ar, id, show_entry, &s);
    if (!rc && !a->json)
        printf("details\n");
    if (!rc)
        rc = pseq_archive_details(ar, id, show_detail, &s);
    if (!rc && !a->json)
        printf("lineage\n");
    if (!rc)
        rc = pseq_archive_lineage(ar, id, show_lineage, &s);
    if (rc) {
        json_decref(s.entry), json_decref(s.lines), json_decref(s.lineage);
        return fail(ar, rc);
    }
    if (!a->json)
        return CLI_OK;
    json_object_set_new(s.entry, "details", s.lines);
    json_object_set_new(s.entry, "lineage", s.lineage);
    return print_json(s.entry);
}

/* ---- add, scrub, export, rebuild ---- */

static int do_add(pseq_archive_t *ar, const args_t *a)
{
    if (a->rest_count < 2)
        return cli_usage_error("no FILE to add");
    int status = CLI_OK;
    for (int i = 1; i < a->rest_count; i++) {
        pseq_archive_added_t added;
        pseq_result_t rc = pseq_archive_add(ar, a->rest[i], a->mode, &added);
        if (rc)
            status = fail(ar, rc);
        else if (added.duplicate)
            cli_warn("%s: already in the archive as %s (same SHA-256); not added again", a->rest[i], added.id);
        else
            printf("%s  %s  (%llu bytes)\n", added.id, added.path, (unsigned long long)added.bytes);
    }
    return status;
}

static void scrub_progress(void *user, uint64_t done, uint64_t total, double seconds)
{
    (void)user;
    char label[96];
    double left = done && total > done ? seconds * (double)(total - done) / (double)done : 0;
    snprintf(label, sizeof label, "scrub, %.0f MB/s, %.0f s left", seconds > 0 ? (double)done / seconds / 1e6 : 0,
             left);
    cli_progress(label, done, total);
}

static void scrub_damage(void *user, const pseq_archive_damage_t *d)
{
    char *last_id = user; /* the recover command once per file */
    int first = strcmp(last_id, d->id) != 0;
    snprintf(last_id, PSEQ_ARCHIVE_ID_CHARS + 1, "%s", d->id);
    if (d->offset == UINT64_MAX)
        printf("%s %s: %s\n", d->id, d->file, d->problem);
    else
        printf("%s %s: %s record at offset %llu: %s\n", d->id, d->file, d->kind, (unsigned long long)d->offset,
               d->problem);
    if (first)
        printf("  recover what is left: pseq recover %s %s-recovered.pseq\n", d->file, d->id);
}

static int do_scrub(pseq_archive_t *ar, const args_t *a)
{
    if (a->rest_count != 1)
        return cli_usage_error("'scrub' takes one archive folder");
    char last_id[PSEQ_ARCHIVE_ID_CHARS + 1] = "";
    pseq_archive_scrub_options_t o = { a->max_rate, a->resume, scrub_progress, scrub_damage, last_id };
    pseq_archive_scrub_report_t rep;
    pseq_result_t rc = pseq_archive_scrub(ar, &o, &rep);
    cli_progress_done();
    printf("scrub%s: %llu file(s), %llu bytes: %llu damaged (%llu record(s)), %llu missing\n",
           rep.resumed ? " (resumed)" : "", (unsigned long long)rep.files, (unsigned long long)rep.bytes,
           (unsigned long long)rep.damaged_files, (unsigned long long)rep.damaged_records,
           (unsigned long long)rep.missing);
    return rc ? fail(ar, rc) : CLI_OK;
}

static int do_export(pseq_archive_t *ar, const args_t *a)
{
    if (!a->bagit)
        return cli_usage_error("export needs --bagit OUT");
    if (a->rest_count < 2)
        return cli_usage_error("no ID to export");
    if (cli_check_output(a->bagit, 0))
        return CLI_FAILED;
    pseq_result_t rc = pseq_archive_export_bagit(ar, (const char *const *)a->rest + 1, (size_t)a->rest_count - 1,
                                                 a->bagit);
    if (rc)
        return fail(ar, rc);
    printf("%s: a BagIt bag of %d file(s); check it with: cd %s && sha256sum -c manifest-sha256.txt\n", a->bagit,
           a->rest_count - 1, a->bagit);
    return CLI_OK;
}

int cmd_archive(int argc, char **argv)
{
    if (argc < 2 || cli_is_help(argv[1])) {
        fputs(usage, argc < 2 ? stderr : stdout);
        return argc < 2 ? CLI_USAGE : CLI_OK;
    }
    static const char *const subs[] = { "init", "add", "ls", "find", "show", "scrub", "export", "rebuild" };
    int known = 0;
    for (size_t i = 0; i < sizeof subs / sizeof *subs; i++)
        known |= strcmp(argv[1], subs[i]) == 0;
    if (!known)
        return cli_usage_error("'%s' is not an archive command", argv[1]);
    args_t a = { .sub = argv[1] };
    int rc = parse(argc, argv, &a);
    if (rc || a.help) {
        if (a.help)
            fputs(usage, stdout);
        return rc;
    }
    const char *dir = a.rest[0];
    pseq_archive_t *ar = NULL;
    pseq_result_t r;
    if (!strcmp(a.sub, "init") || !strcmp(a.sub, "rebuild")) {
        if (a.rest_count != 1)
            return cli_usage_error("'%s' takes one archive folder", a.sub);
        pseq_archive_rebuild_report_t rep;
        r = !strcmp(a.sub, "init") ? pseq_archive_init(&ar, dir) : pseq_archive_rebuild(&ar, dir, &rep);
        if (!r && !strcmp(a.sub, "init"))
            printf("%s: an empty archive\n", dir);
        else if (!r)
            printf("%s: catalog rebuilt from %llu file(s) (%llu skipped)%s%s\n", dir, (unsigned long long)rep.files,
                   (unsigned long long)rep.skipped, *rep.kept_old ? "; the previous one is kept as " : "",
                   rep.kept_old);
        rc = r ? fail(ar, r) : CLI_OK;
        pseq_archive_close(&ar);
        return rc;
    }
    int writable = !strcmp(a.sub, "add") || !strcmp(a.sub, "scrub");
    if ((r = pseq_archive_open(&ar, dir, writable))) {
        rc = fail(ar, r);
    } else if (!strcmp(a.sub, "add")) {
        rc = do_add(ar, &a);
    } else if (!strcmp(a.sub, "ls") || !strcmp(a.sub, "find")) {
        rc = do_find(ar, &a);
    } else if (!strcmp(a.sub, "show")) {
        rc = do_show(ar, &a);
    } else if (!strcmp(a.sub, "scrub")) {
        rc = do_scrub(ar, &a);
    } else {
        rc = do_export(ar, &a);
    }
    pseq_archive_close(&ar);
    return rc;
}
