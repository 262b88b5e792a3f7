/* verify_sphere_view.h — the rule of spec/format.md §6.7 that spans
 * records, checked by pseq verify (verify.c) once its walk is done: a
 * sphere-view probe maps only through the calibration of its camera in force
 * at its frame (§5), which must exist, be of the probe's width and height,
 * and hold a sphere. Not installed. */
#ifndef PSEQ_VERIFY_SPHERE_VIEW_H
#define PSEQ_VERIFY_SPHERE_VIEW_H

#include "internal.h"

/* What the rule needs of a calibration or a sphere-view probe. */
typedef struct {
    uint64_t offset; /* of the record in the file */
    uint32_t camera;
    int64_t frame;   /* the probe's, or the calibration's first (valid_from_frame) */
    uint32_t width, height;
    int has_sphere;  /* calibrations: radius_px > 0 */
} sphere_view_entry_t;

typedef struct {
    sphere_view_entry_t *calibrations, *probes;
    size_t calibration_count, calibration_cap, probe_count, probe_cap;
} sphere_view_rule_t;

/* Note a record whose typed layout already checked out (`p` its decoded
 * payload); other kinds and mappings are ignored. PSEQ_ERR_OUT_OF_MEMORY if
 * the list cannot grow (the rule is then not checked). */
pseq_result_t sphere_view_rule_note(sphere_view_rule_t *rule, const pseq_context_t *ctx, uint64_t offset,
                                    uint16_t kind, const pseq_payload_t *p);

/* Call `fn` once per noted sphere-view probe that breaks the rule, with its
 * offset and a one-line message; the lists are sorted in place.
 * PSEQ_ERR_OUT_OF_MEMORY never: no allocation. */
void sphere_view_rule_check(sphere_view_rule_t *rule, void (*fn)(void *user, uint64_t offset, const char *message),
                            void *user);

/* Free the lists (the rule may be noted into again). */
void sphere_view_rule_free(sphere_view_rule_t *rule, const pseq_context_t *ctx);

#endif /* PSEQ_VERIFY_SPHERE_VIEW_H */
