/* test-tracking.c — the tracking CSV parser (capture/tracking_csv.c) and pose
 * interpolation (capture/pose.c): known poses, every class of bad input with
 * the line it names, the gap and range policy, and a write/read round trip. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "capture/pose.h"
#include "libformat/util/vecmath.h"
#include "capture/tracking_csv.h"

static const char header[] = "frame,time,x,y,z,qw,qx,qy,qz\n";

/* Parse header + body; returns the code and leaves the message. */
static pseq_result_t parse(const char *body, pseq_track_t *t, char *message, int allow_gaps)
{
    char text[8192];
    snprintf(text, sizeof text, "%s%s", header, body);
    pseq_tracking_csv_options_t opt = PSEQ_TRACKING_CSV_OPTIONS;
    opt.allow_gaps = allow_gaps;
    return pseq_tracking_csv_parse("t.csv", text, strlen(text), &opt, t, message);
}

/* The parse must fail with CORRUPT and a message containing `expect`. */
static void expect_error(const char *text, const char *expect)
{
    pseq_track_t t;
    char message[PSEQ_MESSAGE_SIZE] = "";
    pseq_result_t rc = pseq_tracking_csv_parse("t.csv", text, strlen(text), NULL, &t, message);
    if (rc != PSEQ_ERR_CORRUPT || !strstr(message, expect))
        fail_msg("input:\n%s\ngot code %d, message '%s'; expected one containing '%s'", text, rc, message, expect);
    assert_int_equal(t.count, 0);
    assert_null(t.samples);
}

static void test_parse_good(void **state)
{
    (void)state;
    pseq_track_t t;
    char message[PSEQ_MESSAGE_SIZE] = "";
    /* CRLF line ends, a blank line, blanks around fields, a quaternion 1e-4 off unit. */
    const char *body = "0,0.0,1,2,3,1,0,0,0\r\n"
                       "1, 0.04 ,1.5,2,3,0.70710678,0,0,0.70710678\r\n"
                       "\n"
                       "2,0.08,2,2,3,1.0001,0,0,0\n";
    assert_int_equal(parse(body, &t, message, 0), PSEQ_OK);
    assert_int_equal(t.count, 3);
    assert_int_equal(t.samples[1].frame, 1);
    assert_int_equal(t.samples[1].time_us, 40000);
    assert_true(fabs(t.samples[1].position[0] - 1.5) < 1e-15);
    assert_true(fabs(t.samples[2].orientation[0] - 1.0) < 1e-15); /* normalised */
    assert_true(fabs(t.samples[0].quality - 1.0) == 0);
    pseq_track_free(&t);

    /* A byte order mark and the optional quality column. */
    const char *q = "\xEF\xBB\xBF"
                    "frame,time,x,y,z,qw,qx,qy,qz,quality\n5,1,0,0,0,1,0,0,0,0.25\n6,1.5,0,0,0,1,0,0,0,1\n";
    assert_int_equal(pseq_tracking_csv_parse("q.csv", q, strlen(q), NULL, &t, message), PSEQ_OK);
    assert_int_equal(t.count, 2);
    assert_true(t.samples[0].quality == 0.25);
    pseq_track_free(&t);
}

static void test_parse_bad(void **state)
{
    (void)state;
    expect_error("", "t.csv:1: no header line");
    expect_error("frame,time,x,y,z,qw,qx,qy\n", "t.csv:1: the header must be");
    expect_error("frame,time,x,y,z,qw,qx,qy,qq\n0,0,0,0,0,1,0,0,0\n", "t.csv:1: header column 9 is 'qq'");
    expect_error("0,0,0,0,0,1,0,0,0\n", "t.csv:1: header column 1 is '0'");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n", "no samples after the header");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,1,0,0\n", "t.csv:2: 8 columns, expected 9");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,1,0,0,0\n1,1,0,0,0,1,0,0,0,7\n",
                 "t.csv:3: more than 9 columns, expected 9");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,1,0,0,0\n1,0.1,0,zz,0,1,0,0,0\n",
                 "t.csv:3: column y: 'zz' is not a number");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,1,0,0,0\n1,0.1,0,,0,1,0,0,0\n",
                 "t.csv:3: column y: '' is not a number");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0.5,0,0,0,0,1,0,0,0\n", "t.csv:2: column frame: '0.5' is not a whole");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,nan,0,0,0,1,0,0,0\n", "t.csv:2: column time: 'nan' is not finite");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,0,inf,0,0,1,0,0,0\n", "t.csv:2: column x: 'inf' is not finite");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,0.9,0,0,0\n", "t.csv:2: quaternion (0.9, 0, 0, 0) has length 0.9");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,0,0,0,0\n", "t.csv:2: quaternion");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,1,0,0,0\n1,0.1,0,0,0,1,0,0,0\n2,0.1,0,0,0,1,0,0,0\n",
                 "t.csv:4: time 0.100000 s of frame 2 is not after 0.100000 s (line 3)");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,1,0,0,0\n1,0.1,0,0,0,1,0,0,0\n2,0.05,0,0,0,1,0,0,0\n",
                 "t.csv:4: time 0.050000 s of frame 2 is not after");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,1,0,0,0\n1,0.1,0,0,0,1,0,0,0\n1,0.2,0,0,0,1,0,0,0\n",
                 "t.csv:4: frame 1 does not follow frame 1 (line 3)");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,1,0,0,0\n1,0.1,0,0\x01,0,1,0,0,0\n",
                 "t.csv:3: column y: '0?' is not a number");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,1,0,0,0\n1,0.1,0,0,0,1,0,0,0,0\n",
                 "t.csv:3: more than 9 columns");
    expect_error("frame,time,x,y,z,qw,qx,qy,qz,quality\n0,0,0,0,0,1,0,0,0,1.5\n", "t.csv:2: quality 1.5 is outside");
    /* A NUL inside a field is garbage, not the end of the text. */
    static const char nul[] = "frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0\0,0,1,0,0,0\n";
    pseq_track_t t;
    char message[PSEQ_MESSAGE_SIZE];
    assert_int_equal(pseq_tracking_csv_parse("t.csv", nul, sizeof nul - 1, NULL, &t, message), PSEQ_ERR_CORRUPT);
    assert_non_null(strstr(message, "t.csv:2: column y"));
}

static void test_gaps(void **state)
{
    (void)state;
    pseq_track_t t;
    char message[PSEQ_MESSAGE_SIZE] = "";
    /* Frames skip 3 → 6: a gap, named by the line after it. */
    const char *skip = "0,0.00,0,0,0,1,0,0,0\n1,0.04,0,0,0,1,0,0,0\n2,0.08,0,0,0,1,0,0,0\n"
                       "3,0.12,0,0,0,1,0,0,0\n6,0.24,0,0,0,1,0,0,0\n7,0.28,0,0,0,1,0,0,0\n";
    assert_int_equal(parse(skip, &t, message, 0), PSEQ_ERR_CORRUPT);
    assert_non_null(strstr(message, "t.csv:6: tracking gap: frame 6 at 0.240000 s follows frame 3 at 0.120000 s"));
    /* Time jumps while frames stay consecutive: also a gap. */
    const char *pause = "0,0.00,0,0,0,1,0,0,0\n1,0.04,0,0,0,1,0,0,0\n2,0.08,0,0,0,1,0,0,0\n"
                        "3,0.50,0,0,0,1,0,0,0\n4,0.54,0,0,0,1,0,0,0\n";
    assert_int_equal(parse(pause, &t, message, 0), PSEQ_ERR_CORRUPT);
    assert_non_null(strstr(message, "t.csv:5: tracking gap: frame 3 at 0.500000 s"));
    /* Frames every other number, regularly: not a gap. */
    const char *even = "0,0.00,0,0,0,1,0,0,0\n2,0.04,0,0,0,1,0,0,0\n4,0.08,0,0,0,1,0,0,0\n";
    assert_int_equal(parse(even, &t, message, 0), PSEQ_OK);
    pseq_track_free(&t);

    /* Allowed: parsed, and no pose is given inside the gap, but either side is. */
    assert_int_equal(parse(skip, &t, message, 1), PSEQ_OK);
    pseq_pose_policy_t policy;
    assert_int_equal(pseq_pose_policy_default(t.samples, t.count, &policy), PSEQ_OK);
    assert_int_equal(policy.max_step_us, 100000);
    assert_int_equal(policy.max_frame_step, 1);
    assert_int_equal(policy.max_outside_us, 20000);
    pseq_pose_t pose;
    char why[PSEQ_MESSAGE_SIZE] = "";
    assert_int_equal(pseq_pose_at(t.samples, t.count, 180000, &policy, &pose, why), PSEQ_ERR_NOT_FOUND);
    assert_non_null(strstr(why, "time 0.180000 s lies in a tracking gap between frame 3 at 0.120000 s and frame 6"));
    assert_int_equal(pseq_pose_at(t.samples, t.count, 100000, &policy, &pose, why), PSEQ_OK);
    assert_int_equal(pseq_pose_at(t.samples, t.count, 260000, &policy, &pose, why), PSEQ_OK);
    size_t at;
    assert_int_equal(pseq_pose_find_gap(t.samples, t.count, &policy, 0, &at), PSEQ_OK);
    assert_int_equal(at, 4);
    assert_int_equal(pseq_pose_find_gap(t.samples, t.count, &policy, 5, &at), PSEQ_ERR_NOT_FOUND);
    pseq_track_free(&t);
}

static void test_interpolation(void **state)
{
    (void)state;
    /* Two samples 1 s apart: x from 0 to 2, a quarter turn about z. */
    pseq_tracking_sample_t s[3];
    memset(s, 0, sizeof s);
    const double z[3] = { 0, 0, 1 };
    for (int i = 0; i < 3; i++) {
        s[i].frame = i;
        s[i].time_us = i * 1000000;
        s[i].position[0] = 2.0 * i;
        s[i].position[1] = i == 2 ? 5.0 : 0.0;
        pseq_quat_from_axis_angle(z, i * PSEQ_PI / 2, s[i].orientation);
        s[i].quality = 1.0 - 0.5 * i;
    }
    pseq_pose_policy_t policy;
    assert_int_equal(pseq_pose_policy_default(s, 3, &policy), PSEQ_OK);
    pseq_pose_t p;
    assert_int_equal(pseq_pose_at(s, 3, 250000, &policy, &p, NULL), PSEQ_OK);
    assert_true(fabs(p.position[0] - 0.5) < 1e-12);
    assert_true(fabs(p.position[1]) < 1e-12);
    assert_true(fabs(p.quality - 0.875) < 1e-12);
    /* SLERP: a quarter of the quarter turn is 22.5° about z. */
    double expect[4];
    pseq_quat_from_axis_angle(z, PSEQ_PI / 8, expect);
    for (int k = 0; k < 4; k++)
        assert_true(fabs(p.orientation[k] - expect[k]) < 1e-12);
    /* Rotating +x gives the direction at 22.5°. */
    double v[3] = { 1, 0, 0 }, r[3];
    pseq_quat_rotate(p.orientation, v, r);
    assert_true(fabs(r[0] - cos(PSEQ_PI / 8)) < 1e-12 && fabs(r[1] - sin(PSEQ_PI / 8)) < 1e-12);
    /* Second interval, and exact sample times. */
    assert_int_equal(pseq_pose_at(s, 3, 1500000, &policy, &p, NULL), PSEQ_OK);
    assert_true(fabs(p.position[0] - 3.0) < 1e-12 && fabs(p.position[1] - 2.5) < 1e-12);
    pseq_quat_from_axis_angle(z, 3 * PSEQ_PI / 4, expect);
    for (int k = 0; k < 4; k++)
        assert_true(fabs(p.orientation[k] - expect[k]) < 1e-12);
    assert_int_equal(pseq_pose_at(s, 3, 2000000, &policy, &p, NULL), PSEQ_OK);
    assert_true(p.position[0] == 4.0);
    /* The shortest arc: the same rotation with the opposite sign interpolates nowhere. */
    pseq_tracking_sample_t flip[2];
    memcpy(flip, s, sizeof flip);
    for (int k = 0; k < 4; k++)
        flip[1].orientation[k] = -s[0].orientation[k];
    assert_int_equal(pseq_pose_at(flip, 2, 500000, &policy, &p, NULL), PSEQ_OK);
    assert_true(fabs(fabs(p.orientation[0]) - 1) < 1e-12);

    /* Outside: held within half a step, refused beyond, with the reason. */
    char why[PSEQ_MESSAGE_SIZE];
    assert_int_equal(pseq_pose_at(s, 3, -400000, &policy, &p, why), PSEQ_OK);
    assert_true(p.position[0] == 0.0);
    assert_int_equal(pseq_pose_at(s, 3, -600000, &policy, &p, why), PSEQ_ERR_NOT_FOUND);
    assert_non_null(strstr(why, "time -0.600000 s is before the tracked range (first sample: frame 0 at 0.000000 s)"));
    assert_int_equal(pseq_pose_at(s, 3, 2600000, &policy, &p, why), PSEQ_ERR_NOT_FOUND);
    assert_non_null(strstr(why, "after the tracked range (last sample: frame 2 at 2.000000 s)"));
    pseq_pose_policy_t strict = { 0, 0, 0 };
    assert_int_equal(pseq_pose_at(s, 3, -1, &strict, &p, why), PSEQ_ERR_NOT_FOUND);
    assert_int_equal(pseq_pose_at(s, 0, 0, &strict, &p, why), PSEQ_ERR_INVALID_ARGUMENT);
}

static void test_round_trip(void **state)
{
    (void)state;
    char dir[] = "/tmp/test-tracking-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[256];
    snprintf(path, sizeof path, "%s/track.csv", dir);
    pseq_tracking_sample_t s[50];
    const double axis[3] = { 0.6, 0, 0.8 };
    for (int i = 0; i < 50; i++) {
        memset(&s[i], 0, sizeof s[i]);
        s[i].frame = 100 + i;
        s[i].time_us = 1234567 + i * 10001;
        s[i].position[0] = 0.1 * i + 1e-9;
        s[i].position[1] = -3.0 / (i + 1);
        s[i].position[2] = 1e5;
        pseq_quat_from_axis_angle(axis, 0.07 * i, s[i].orientation);
        s[i].quality = i / 49.0;
    }
    char message[PSEQ_MESSAGE_SIZE] = "";
    assert_int_equal(pseq_tracking_csv_write(path, s, 50, message), PSEQ_OK);
    pseq_track_t t;
    assert_int_equal(pseq_tracking_csv_read(path, NULL, &t, message), PSEQ_OK);
    assert_int_equal(t.count, 50);
    for (int i = 0; i < 50; i++) {
        assert_int_equal(t.samples[i].frame, s[i].frame);
        assert_int_equal(t.samples[i].time_us, s[i].time_us);
        assert_memory_equal(t.samples[i].position, s[i].position, sizeof s[i].position);
        assert_true(t.samples[i].quality == s[i].quality);
        for (int k = 0; k < 4; k++)
            assert_true(fabs(t.samples[i].orientation[k] - s[i].orientation[k]) < 1e-15);
    }
    pseq_track_free(&t);
    /* A missing file names itself. */
    char missing[300];
    snprintf(missing, sizeof missing, "%s/none.csv", dir);
    assert_int_equal(pseq_tracking_csv_read(missing, NULL, &t, message), PSEQ_ERR_IO);
    assert_non_null(strstr(message, "none.csv: No such file"));
    unlink(path);
    rmdir(dir);
}

static void test_limits(void **state)
{
    (void)state;
    pseq_tracking_csv_options_t opt = PSEQ_TRACKING_CSV_OPTIONS;
    opt.max_samples = 2;
    const char *text = "frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,1,0,0,0\n1,1,0,0,0,1,0,0,0\n2,2,0,0,0,1,0,0,0\n";
    pseq_track_t t;
    char message[PSEQ_MESSAGE_SIZE];
    assert_int_equal(pseq_tracking_csv_parse("t.csv", text, strlen(text), &opt, &t, message), PSEQ_ERR_LIMIT);
    assert_non_null(strstr(message, "t.csv:4: more than 2 samples"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_good), cmocka_unit_test(test_parse_bad),  cmocka_unit_test(test_gaps),
        cmocka_unit_test(test_interpolation), cmocka_unit_test(test_round_trip), cmocka_unit_test(test_limits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
