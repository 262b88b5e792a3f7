/* test-track-associate.c — the association of sightings from frame to frame into
 * landmarks (capture/track_associate.c, spec/tracking.md §3) on blobs the
 * test makes itself: lamps at points and lights at infinity, seen from a rig
 * whose path and orientation the test chooses, each blob's direction the
 * unit vector to its light in the rig frame. The ids it gives must follow
 * each light — through a half turn of the rig between two frames (§3.3: a
 * serpentine's pass change), marked as a turn — and a pass that starts over
 * between two frames must be marked as a jump. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "capture/track_associate.h"

#define FRAMES 30
#define LAMPS 4
#define FAR 4
#define LIGHTS (LAMPS + FAR)

static const double lamps[LAMPS][3] = { { -0.6, 0.5, 0.2 }, { 0.7, 0.6, -0.3 }, { 0.1, 1.1, 0.5 }, { -0.5, -0.3, 0.9 } };
static const double far[FAR][3] = { { -0.928, 0.074, 0.364 }, { 0.831, 0.021, -0.556 }, { -0.3, 0.9, -0.3 },
                                    { 0.619, 0.463, 0.634 } };

typedef struct session {
    pseq_blob_t blobs[FRAMES][LIGHTS];
    size_t counts[FRAMES];
    int light[FRAMES][LIGHTS]; /* which light each blob is */
    /* what pseq_associate made of it */
    uint32_t ids[FRAMES][LIGHTS];
    size_t count;
    uint8_t motion[FRAMES];
} session_t;

/* Frame f's pose: along z from −0.35 to 0.35 over each pass of FRAMES / 2;
 * the second pass 0.1 m to the side, either back the other way turned by a
 * half turn about +y (serpentine) or along z again, unturned (raster). The
 * blobs are listed in an order that changes with the frame. */
static void make(session_t *s, int serpentine)
{
    memset(s, 0, sizeof *s);
    int half = FRAMES / 2;
    for (int f = 0; f < FRAMES; f++) {
        int pass = f >= half, j = f - pass * half;
        double along = -0.35 + 0.7 * j / (half - 1), pos[3] = { 0.1 * pass, 0, along };
        int turned = pass && serpentine;
        if (turned)
            pos[2] = -along;
        for (int n = 0; n < LIGHTS; n++) {
            int l = (n + f) % LIGHTS;
            double d[3];
            for (int k = 0; k < 3; k++)
                d[k] = l < LAMPS ? lamps[l][k] - pos[k] : far[l - LAMPS][k];
            if (turned) /* the world seen from a rig turned by π about +y */
                d[0] = -d[0], d[2] = -d[2];
            double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            pseq_blob_t *b = &s->blobs[f][n];
            for (int k = 0; k < 3; k++)
                b->direction[k] = d[k] / len;
            b->flux = l < LAMPS ? 2 / (len * len) : 0.5 + 0.1 * l;
            b->sigma_rad = 1e-3;
            s->light[f][n] = l;
        }
        s->counts[f] = LIGHTS;
    }
}

static void associate(session_t *s)
{
    const pseq_blob_t *bl[FRAMES];
    uint32_t *id[FRAMES];
    for (int f = 0; f < FRAMES; f++)
        bl[f] = s->blobs[f], id[f] = s->ids[f];
    pseq_associate_options_t o;
    pseq_associate_options_default(&o);
    assert_int_equal(pseq_associate(bl, s->counts, FRAMES, &o, id, &s->count, s->motion), PSEQ_OK);
}

/* Whether every light has one id over the frames from..to−1, and no two share one. */
static int one_id_each(const session_t *s, int from, int to)
{
    uint32_t of[LIGHTS];
    for (int l = 0; l < LIGHTS; l++)
        of[l] = UINT32_MAX;
    for (int f = from; f < to; f++)
        for (int n = 0; n < LIGHTS; n++) {
            int l = s->light[f][n];
            if (of[l] == UINT32_MAX)
                of[l] = s->ids[f][n];
            else if (of[l] != s->ids[f][n])
                return 0;
        }
    for (int a = 0; a < LIGHTS; a++)
        for (int b = a + 1; b < LIGHTS; b++)
            if (of[a] == of[b])
                return 0;
    return 1;
}

static void test_one_pass(void **st)
{
    (void)st;
    static session_t s;
    make(&s, 1);
    associate(&s);
    assert_true(one_id_each(&s, 0, FRAMES / 2));
    for (int f = 0; f < FRAMES / 2; f++)
        assert_int_equal(s.motion[f], 0);
}

/* The half turn: every light keeps its id across it, the frame is marked as
 * a turn, no other is. */
static void test_serpentine_turn(void **st)
{
    (void)st;
    static session_t s;
    make(&s, 1);
    associate(&s);
    assert_true(one_id_each(&s, 0, FRAMES));
    assert_int_equal(s.count, LIGHTS);
    for (int f = 0; f < FRAMES; f++)
        assert_int_equal(s.motion[f], f == FRAMES / 2 ? PSEQ_ASSOCIATE_TURN : 0);
}

/* Blobs that no rotation of the last frame's explains (the second pass's
 * lights replaced by others in directions drawn at random): no turn is
 * claimed, the frame is a jump. */
static void test_no_false_turn(void **st)
{
    (void)st;
    static session_t s;
    make(&s, 1);
    uint64_t x = 0x9e3779b97f4a7c15ull;
    double other[LIGHTS][3];
    for (int l = 0; l < LIGHTS; l++) {
        double len = 0;
        for (int k = 0; k < 3; k++) {
            x ^= x << 13, x ^= x >> 7, x ^= x << 17;
            other[l][k] = (double)(x >> 11) / 9007199254740992.0 * 2 - 1;
            len += other[l][k] * other[l][k];
        }
        for (int k = 0; k < 3; k++)
            other[l][k] /= sqrt(len);
    }
    for (int f = FRAMES / 2; f < FRAMES; f++)
        for (int n = 0; n < LIGHTS; n++)
            memcpy(s.blobs[f][n].direction, other[s.light[f][n]], sizeof other[0]);
    associate(&s);
    assert_int_equal(s.motion[FRAMES / 2], PSEQ_ASSOCIATE_JUMP);
    assert_true(one_id_each(&s, FRAMES / 2, FRAMES));
    assert_true(s.count >= LIGHTS + LIGHTS / 2);
}

/* A raster: the second pass starts 0.7 m back without turning. The distant
 * lights keep their ids (their directions do not change), the lamps start
 * new ones, and the frame is a jump. */
static void test_raster_jump(void **st)
{
    (void)st;
    static session_t s;
    make(&s, 0);
    associate(&s);
    assert_int_equal(s.count, LIGHTS + LAMPS);
    assert_true(one_id_each(&s, 0, FRAMES / 2));
    assert_true(one_id_each(&s, FRAMES / 2, FRAMES));
    for (int f = 0; f < FRAMES; f++)
        assert_int_equal(s.motion[f], f == FRAMES / 2 ? PSEQ_ASSOCIATE_JUMP : 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_one_pass),
        cmocka_unit_test(test_serpentine_turn),
        cmocka_unit_test(test_no_false_turn),
        cmocka_unit_test(test_raster_jump),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
