/* track_associate.h — which blobs of successive frames are the same
 * landmark (spec/tracking.md §3): each blob is linked to the landmark last
 * seen nearest to its direction in the rig frame, within a gate, with a
 * similar flux; the rest start new landmarks. Where the rig turns between
 * two frames faster than the gate follows (a pass change), one rotation
 * fitted to the blobs carries the landmarks across (§3.3). */
#ifndef PSEQ_TRACK_ASSOCIATE_H
#define PSEQ_TRACK_ASSOCIATE_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "track_detect.h"

typedef struct pseq_associate_options {
    double gate_deg;       /* largest move of a landmark between sightings (default 4) */
    double flux_ratio;     /* largest change of flux between sightings (default 100: a lamp behind a grating dims and brightens as the bars pass it) */
    uint32_t max_missing;  /* frames a landmark may go unseen and still be linked (default 30) */
} pseq_associate_options_t;

void pseq_associate_options_default(pseq_associate_options_t *o);

/* What `turned` says of a frame (§3.3). */
enum {
    PSEQ_ASSOCIATE_TURN = 1, /* linked to the last frame through a rotation of the rig */
    PSEQ_ASSOCIATE_JUMP = 2, /* two or more of the last frame's landmarks lost and two or more new ones at once, no
                                turn explaining it: the rig moved further than association follows */
};

/* blobs[f][0..counts[f]) are frame f's, f in 0..frame_count; landmark_of[f]
 * (same shape) receives each blob's landmark id, *landmark_count the number of
 * ids; turned (frame_count entries, or NULL) is 1 at every frame f whose
 * links to frame f − 1 needed such a turn. PSEQ_ERR_OUT_OF_MEMORY. */
pseq_result_t pseq_associate(const pseq_blob_t *const *blobs, const size_t *counts, size_t frame_count,
                             const pseq_associate_options_t *o, uint32_t **landmark_of, size_t *landmark_count,
                             uint8_t *turned);

#endif /* PSEQ_TRACK_ASSOCIATE_H */
