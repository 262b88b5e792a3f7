/* truth_volume.h — a probe volume from the simulator's noise-free latlong
 * probes (records flagged ground truth), for `pseq fig9` and `pseq fig7`:
 * the light exactly as an ideal rig would have recorded it through the
 * mirror sphere, so that the renders measure the lookup, not the assembly.
 * A volume assembled from the raw frames (pseq assemble) can be given
 * instead wherever one is taken. */
#ifndef PSEQ_TRUTH_VOLUME_H
#define PSEQ_TRUTH_VOLUME_H

#include "pseq.h"

/* Read `in` (a simulator container) and write `out` (overwritten) holding
 * one volume: the ground-truth latlong probes ordered along the principal
 * axis of their positions, each entry's orientation the tracked pose of
 * its frame, the sphere view of the reference camera's calibration.
 * On failure `message` (512 bytes) names the file and the problem. */
pseq_result_t truth_volume_write(const char *in, const char *out, char message[512]);

#endif /* PSEQ_TRUTH_VOLUME_H */
