/* track_bridge.h — a jump between two frames (spec/tracking.md §3.4): the
 * rig moved further than the association follows (a pass that starts over),
 * so the lamps on the two sides carry different landmark ids and nothing
 * ties the sides' positions. Each side is solved alone, and the lamps are
 * matched by their solved places under one similarity transform. */
#ifndef PSEQ_TRACK_BRIDGE_H
#define PSEQ_TRACK_BRIDGE_H

#include <stddef.h>
#include <stdint.h>

#include "track_solver.h"

/* The sides of the jump at frame `jump` are the frames [from, jump) and
 * [jump, to) of `pb` (whose obs are those of every frame; its gauge and
 * priors are used for both sides' solves, with the length of each side as
 * its unit). On success the sightings of the second side's matched lamps
 * are renamed to the first side's landmark ids (in obs, which is pb->obs)
 * and the count of lamps matched is returned; 0 when no match was found
 * (nothing changed) or a side could not be solved. */
size_t pseq_bridge_jump(const pseq_tracker_problem_t *pb, pseq_tracker_obs_t *obs, size_t from, size_t jump,
                        size_t to);

/* lamp[l] = 1 for the landmarks (0..landmarks) that are lamps in the room
 * by the solved `frames` (§3.4): their sightings' directions, turned into
 * the solver frame, move more than 1° from their first sighting's (the rays
 * of a distant light stay parallel: it ties orientations only). 0 when out
 * of memory. */
int pseq_lamp_flags(const pseq_tracker_obs_t *obs, size_t n_obs, const pseq_tracker_frame_t *frames,
                    size_t landmarks, uint8_t *lamp);

#endif /* PSEQ_TRACK_BRIDGE_H */
