/* fixture.h — containers with known content for the export and conversion
 * tests and benchmarks: probes (and a volume) whose radiance is an analytic
 * function of direction and position, so every output can be checked
 * against the truth. Directions of latlong pixels are computed here from
 * OpenEXR's own formula (ImfEnvmap.cpp), independently of libpseq. */
#ifndef PSEQ_TEST_FIXTURE_H
#define PSEQ_TEST_FIXTURE_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "pseq_records.h"

typedef struct fixture {
    uint32_t probes;       /* K probes (frames first_frame.., z = k·spacing) */
    int64_t first_frame;
    double spacing_m;
    uint32_t width, height;
    uint32_t pixel_type;   /* of the probe records */
    int with_probes;       /* write probe records */
    int with_volume;       /* write a float latlong volume of the same K probes */
    int with_truth;        /* also ground-truth probes (exact float radiance) */
    int codec;             /* PSEQ_CODEC_* for all records but the volume */
    int volume_codec;
    int constant_z;        /* the same light at every position (s = 1 below) */
} fixture_t;
#define FIXTURE_DEFAULTS { 8, 100, 0.01, 64, 32, PSEQ_PIXEL_HALF, 1, 0, 0, PSEQ_CODEC_ZSTD, PSEQ_CODEC_NONE, 0 }

/* Capture axis of every fixture: origin and direction (world), and the
 * rig → world rotation of every probe (30° about +y). */
extern const double fixture_axis_origin[3];
extern const double fixture_axis_direction[3];
extern const double fixture_orientation[4];

/* The radiance of the fixture's light field at axis position z (metres)
 * in world direction d (unit): out[3]. Smooth, positive, different in every
 * channel and axis: R grows towards +x, G towards +y, B towards +z, all
 * linear in z (pass z = 0 for the constant_z fixture). */
void fixture_radiance(const double d[3], double z, double out[3]);

/* Unit direction of the centre of latlong pixel (x, y) of a W×H image
 * (OpenEXR's orientation, centres at (x+0.5)/W). */
void fixture_latlong_direction(uint32_t width, uint32_t height, double x, double y, double d[3]);

/* A fresh temporary folder (mkdtemp under $TMPDIR or /tmp), and its
 * removal with everything in it (one level deep: tests write flat). */
char *fixture_tmpdir(void);
void fixture_rmdir(char *dir);
/* dir/name in a static buffer per call slot (0..3). */
const char *fixture_path(const char *dir, const char *name, int slot);

/* ‖a − b‖/‖b‖ over n floats. */
double fixture_rel_rmse(const float *a, const float *b, size_t n);

/* Write the container; PSEQ_OK or a code with a message on stderr. */
pseq_result_t fixture_write(const char *path, const fixture_t *f);

#endif /* PSEQ_TEST_FIXTURE_H */
