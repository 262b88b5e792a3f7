/* fuzz-tracking-csv.c — the tracking CSV parser (capture/tracking_csv.c) on
 * arbitrary bytes: it must return a code without crashing, leak nothing, and
 * on success give samples that obey its own rules. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "capture/tracking_csv.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    for (int allow = 0; allow < 2; allow++) {
        pseq_tracking_csv_options_t opt = PSEQ_TRACKING_CSV_OPTIONS;
        opt.allow_gaps = allow;
        opt.max_samples = 4096;
        pseq_track_t t;
        char message[PSEQ_MESSAGE_SIZE];
        if (pseq_tracking_csv_parse("fuzz.csv", (const char *)data, size, &opt, &t, message) != PSEQ_OK)
            continue;
        pseq_pose_policy_t policy;
        if (t.count == 0 || pseq_pose_policy_default(t.samples, t.count, &policy) != PSEQ_OK)
            abort();
        for (size_t i = 0; i < t.count; i++) {
            const pseq_tracking_sample_t *s = &t.samples[i];
            double n = sqrt(s->orientation[0] * s->orientation[0] + s->orientation[1] * s->orientation[1] +
                            s->orientation[2] * s->orientation[2] + s->orientation[3] * s->orientation[3]);
            if (fabs(n - 1) > 1e-9 || (i > 0 && (s->time_us <= s[-1].time_us || s->frame <= s[-1].frame)))
                abort();
            pseq_pose_t pose;
            if (pseq_pose_at(t.samples, t.count, s->time_us, &policy, &pose, message) != PSEQ_OK)
                abort();
            if (i > 0)
                (void)pseq_pose_at(t.samples, t.count, s->time_us - (s->time_us - s[-1].time_us) / 2, &policy, &pose,
                                   message);
        }
        pseq_track_free(&t);
    }
    return 0;
}
