/* make-golden.c — writes the golden corpus of tests/files (see its README).
 * Run by `make golden` when the corpus must change; the files are committed,
 * and test-golden checks that each still gives exactly its expected codes.
 * The damaged files are made by editing the bytes as spec/format.md lays
 * them out, re-hashing where the damage must get past a checksum. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <xxhash.h>

#include "fixtures.h"
#include "pseq.h"
#include "pseq_records.h"

static const char *outdir;

static void save(const char *name, const uint8_t *d, size_t n)
{
    char p[2048];
    snprintf(p, sizeof p, "%s/%s", outdir, name);
    fixture_write(p, d, n);
    printf("wrote %s (%zu bytes)\n", p, n);
}

static void put64(uint8_t *p, uint64_t v) { memcpy(p, &v, 8); }
static uint64_t get64(const uint8_t *p)
{
    uint64_t v;
    memcpy(&v, p, 8);
    return v;
}
static void rehash_file_header(uint8_t *d, size_t n)
{
    put64(d + 56, XXH3_64bits(d, 56));
    put64(d + n - 64 + 24, get64(d + 56)); /* the footer's copy (§8) */
    put64(d + n - 16, XXH3_64bits(d + n - 64, 48));
}
static void rehash_record(uint8_t *rec) { put64(rec + 56, XXH3_64bits(rec, 56)); }
static void rehash_payload(uint8_t *rec)
{
    uint64_t stored = get64(rec + 32);
    put64(rec + 48, XXH3_64bits(rec + 64, (stored + 63) & ~63ull));
    rehash_record(rec);
}
static void rehash_footer(uint8_t *d, size_t n) { put64(d + n - 16, XXH3_64bits(d + n - 64, 48)); }

/* Offset of the k-th record header, walking from 64. */
static size_t record_at(const uint8_t *d, int k)
{
    size_t off = 64;
    while (k-- > 0)
        off += 64 + ((get64(d + off + 32) + 63) & ~63ull);
    return off;
}

static uint8_t *write_and_read(const char *tmpname, int codec, size_t *n, void (*extra)(pseq_writer_t *))
{
    char p[2048];
    snprintf(p, sizeof p, "%s/%s", outdir, tmpname);
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.codec = (uint8_t)codec;
    o.sync = PSEQ_SYNC_NEVER;
    o.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    pseq_writer_open(&w, p, NULL, &o);
    extra(w);
    if (pseq_writer_finish(w)) {
        fprintf(stderr, "%s\n", pseq_writer_message(w));
        exit(1);
    }
    pseq_writer_close(&w);
    uint8_t *d = fixture_read(p, n);
    remove(p);
    return d;
}

static void minimal(pseq_writer_t *w)
{
    pseq_kv_t kv = { "name", "minimal" };
    pseq_write_session(w, &kv, 1);
}

static void with_unknown_kind(pseq_writer_t *w)
{
    minimal(w);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(300);
    pseq_span_t s = { "a record of a kind from a later minor version", 45 };
    pseq_writer_append(w, &h, &s, 1);
}

static void bad_exponent(pseq_writer_t *w)
{
    uint8_t m[16] = { 0 }, e[8];
    memset(e, 0x77, sizeof e); /* exponent 7 */
    pseq_raw_frame_t fr = { 0, 0, 0, 4, 4, 4, 4, 0, m, e }; /* N = 4 */
    pseq_write_raw_frame(w, &fr);
}

/* Record k's camera (header, payload offset 4, index entry) set to
 * FFFFFFFF, "no camera", everything re-hashed: only the value is wrong.
 * The file must have an uncompressed index (codec none). */
static void set_no_camera(uint8_t *d, size_t n, int k)
{
    size_t rec = record_at(d, k), idx = get64(d + n - 64);
    memset(d + rec + 12, 0xFF, 4);
    memset(d + rec + 64 + 4, 0xFF, 4);
    rehash_payload(d + rec);
    memset(d + idx + 64 + (size_t)k * 64 + 16, 0xFF, 4);
    put64(d + idx + 64 + (size_t)k * 64 + 56, get64(d + rec + 48));
    rehash_payload(d + idx);
}

static void one_camera(pseq_writer_t *w)
{
    pseq_camera_t c = { 0, PSEQ_BAND_RED, 4, 4, 8, 4, "red" };
    pseq_write_camera(w, &c);
}

static void one_raw_frame(pseq_writer_t *w)
{
    uint8_t m[16] = { 0 }, e[8] = { 0 };
    pseq_raw_frame_t fr = { 0, 0, 0, 4, 4, 4, 4, 0, m, e };
    pseq_write_raw_frame(w, &fr);
}

static void infinite_probe(pseq_writer_t *w)
{
    float px[4 * 2 * 3] = { 0 };
    pseq_probe_t p = { 3, 1000, PSEQ_NO_CAMERA, PSEQ_MAP_LATLONG, 4, 2, 3, PSEQ_PIXEL_FLOAT, 0,
                       { -INFINITY, 0, 0 }, { 1, 0, 0, 0 }, NAN, px };
    pseq_write_probe(w, &p);
}

/* Camera 0's own view of the sphere (4x4, frame 3) with a calibration of
 * 8x8: its view is in other pixels, so nothing says how the probe maps. */
static void sphere_view_other_size(pseq_writer_t *w)
{
    pseq_camera_t cam = { 0, PSEQ_BAND_MONO, 8, 8, 16, 1, "imported" };
    pseq_write_camera(w, &cam);
    pseq_exposure_t one = { 1, 1, 1 };
    pseq_calibration_t c = { .camera = 0, .valid_from_frame = 0, .width = 8, .height = 8, .exposure_count = 1,
                             .exposures = &one, .saturation_level = 65504,
                             .sphere = { { 4, 4 }, 4, 0.04, PSEQ_VIEW_ORTHOGRAPHIC, 0, 0 },
                             .alignment = { 1, 0, 0, 0 } };
    pseq_write_calibration(w, &c);
    float px[4 * 4 * 3] = { 0 };
    pseq_probe_t p = { 3, 0, 0, PSEQ_MAP_SPHERE_VIEW, 4, 4, 3, PSEQ_PIXEL_FLOAT, 0,
                       { 0, 0, 0 }, { 1, 0, 0, 0 }, NAN, px };
    pseq_write_probe(w, &p);
}

int main(int argc, char **argv)
{
    outdir = argc > 1 ? argv[1] : ".";
    size_t n;
    uint8_t *d;

    d = write_and_read("tmp.pseq", PSEQ_CODEC_ZSTD, &n, minimal);
    save("good-minimal.pseq", d, n);

    /* A later minor version is read (§12). */
    d[10] = 7;
    rehash_file_header(d, n);
    save("good-minor-version.pseq", d, n);
    /* Another major version is refused. */
    d[10] = 0;
    d[8] = 2;
    rehash_file_header(d, n);
    save("bad-major-version.pseq", d, n);
    free(d);

    d = write_and_read("tmp.pseq", PSEQ_CODEC_ZSTD, &n, minimal);
    d[1] = 'X';
    save("bad-magic.pseq", d, n);
    free(d);

    d = write_and_read("tmp.pseq", PSEQ_CODEC_ZSTD, &n, with_unknown_kind);
    save("good-unknown-kind.pseq", d, n);
    free(d);

    char sample[2048];
    snprintf(sample, sizeof sample, "%s/tmp.pseq", outdir);
    fixture_write_sample(sample, PSEQ_CODEC_ZSTD, NULL);
    d = fixture_read(sample, &n);
    save("good-every-kind.pseq", d, n);

    uint8_t *c = malloc(n);
    /* Cut short in the middle: no footer, no index. */
    save("bad-truncated.pseq", d, n / 2 + 13);
    /* A flipped bit in a record header. */
    memcpy(c, d, n);
    c[record_at(c, 1) + 20] ^= 0x10;
    save("bad-record-header-checksum.pseq", c, n);
    /* A flipped bit in a raw frame's payload. */
    memcpy(c, d, n);
    c[record_at(c, 5) + 64 + 40] ^= 0x01;
    save("bad-payload-checksum.pseq", c, n);
    /* A flipped bit in the footer. */
    memcpy(c, d, n);
    c[n - 40] ^= 0x01;
    save("bad-footer-checksum.pseq", c, n);
    /* A footer claiming 2^62 records. */
    memcpy(c, d, n);
    put64(c + n - 56, 1ull << 62);
    rehash_footer(c, n);
    save("bad-hostile-record-count.pseq", c, n);
    /* A record header re-hashed with another frame number: the index disagrees. */
    memcpy(c, d, n);
    c[record_at(c, 6) + 16] ^= 0x04;
    rehash_record(c + record_at(c, 6));
    save("bad-index-mismatch.pseq", c, n);
    /* zstd garbage behind valid checksums. */
    memcpy(c, d, n);
    size_t r5 = record_at(c, 5);
    c[r5 + 64] ^= 0xFF; /* no longer a zstd frame magic */
    rehash_payload(c + r5);
    /* and its index entry's copy of the payload hash */
    {
        size_t idx = get64(c + n - 64);
        size_t entries = idx + 64;
        /* the index of this small file is stored uncompressed (§8: entry 5) */
        if (c[idx + 8] == 0) {
            put64(c + entries + 5 * 64 + 56, get64(c + r5 + 48));
            rehash_payload(c + idx);
        }
    }
    save("bad-zstd-garbage.pseq", c, n);
    free(c);
    free(d);
    remove(sample);

    d = write_and_read("tmp.pseq", PSEQ_CODEC_NONE, &n, bad_exponent);
    save("bad-exponent-out-of-range.pseq", d, n);
    free(d);

    /* Camera id FFFFFFFF where a record must name a camera (§6.2, §6.4). */
    d = write_and_read("tmp.pseq", PSEQ_CODEC_NONE, &n, one_camera);
    set_no_camera(d, n, 0);
    save("bad-camera-no-camera.pseq", d, n);
    free(d);
    d = write_and_read("tmp.pseq", PSEQ_CODEC_NONE, &n, one_raw_frame);
    set_no_camera(d, n, 0);
    save("bad-raw-frame-no-camera.pseq", d, n);
    free(d);
    /* A probe at x = -inf (what a tracking CSV with x = ±1e308 once gave). */
    d = write_and_read("tmp.pseq", PSEQ_CODEC_NONE, &n, infinite_probe);
    save("bad-probe-infinite-position.pseq", d, n);
    free(d);

    /* A sphere-view probe whose camera's calibration is of another size (§6.7). */
    d = write_and_read("tmp.pseq", PSEQ_CODEC_NONE, &n, sphere_view_other_size);
    save("bad-sphere-view-calibration-size.pseq", d, n);
    free(d);

    save("bad-empty.pseq", (const uint8_t *)"", 0);
    return 0;
}
