/* pseq_probes.h — choosing probes in a container, from probe records or
 * from the slices of a probe volume, and getting their pixels; shared by
 * the exporters and converters of libpseq-export. */
#ifndef PSEQ_PROBES_H
#define PSEQ_PROBES_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "pseq_records.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Which probes: frames and axis positions within closed ranges (open ends:
 * INT64_MIN/INT64_MAX, -INFINITY/INFINITY), one camera or any. */
enum {
    PSEQ_SELECT_MEASURED = 0,     /* probes not marked as ground truth */
    PSEQ_SELECT_GROUND_TRUTH = 1, /* only the simulator's noise-free probes */
    PSEQ_SELECT_BOTH = 2
};
/* Probe records pseq assemble derived (PSEQ_PROBE_ASSEMBLED) and the ones it
 * derived them from (imported or recorded). */
enum {
    PSEQ_SELECT_PREFER_ASSEMBLED = 0, /* both, but where a frame and camera have an assembled
                                         probe, that one alone: what a user means by the frame */
    PSEQ_SELECT_UNASSEMBLED = 1,      /* only probes not derived by pseq assemble */
    PSEQ_SELECT_EVERY = 2             /* both, side by side */
};
typedef struct pseq_probe_selection {
    int64_t frame_first, frame_last;
    double z_first_m, z_last_m;   /* probes with unknown axis_z pass only when both are infinite */
    uint32_t camera;              /* PSEQ_ANY_CAMERA, PSEQ_NO_CAMERA (RGB probes) or an id */
    uint32_t truth;               /* PSEQ_SELECT_* */
    int from_volume;              /* take the slices of the first volume record instead of probes */
    const int64_t (*frame_sets)[2]; /* with frame_set_count > 0: a frame must also lie in one of */
    size_t frame_set_count;         /*   these closed ranges [first, last] (a chosen set) */
    uint32_t assembled;             /* PSEQ_SELECT_PREFER_ASSEMBLED, _UNASSEMBLED or _EVERY */
} pseq_probe_selection_t;
#define PSEQ_PROBE_SELECTION_ALL \
    { INT64_MIN, INT64_MAX, -INFINITY, INFINITY, PSEQ_ANY_CAMERA, PSEQ_SELECT_MEASURED, 0, NULL, 0, \
      PSEQ_SELECT_PREFER_ASSEMBLED }

/* One chosen probe: where it is and its header (pixels NULL). */
typedef struct pseq_probe_item {
    size_t record;      /* record index in the reader */
    uint32_t slice;     /* slice of a volume record; 0 for probe records */
    pseq_probe_t header;
} pseq_probe_item_t;

typedef struct pseq_probe_list {
    size_t count;
    pseq_probe_item_t *items; /* in file order (volume slices in z order); free with pseq_probe_list_free */
    size_t superseded;        /* probes left out for an assembled one of the same frame and camera */
} pseq_probe_list_t;

/* List the probes of `r` that `sel` chooses. Reads each probe's fixed part
 * (compressed probes are decoded once to reach it). PSEQ_ERR_NOT_FOUND,
 * with a message, when the file has no probes (or no volume, if
 * from_volume) or none is chosen. `message` has 512 bytes. */
pseq_result_t pseq_probes_select(pseq_reader_t *r, const pseq_probe_selection_t *sel, pseq_probe_list_t *list,
                                 char message[512]);
void pseq_probe_list_free(pseq_probe_list_t *list);

/* Loading listed probes one after another. The loader keeps the record it
 * loaded last, so the slices of one volume cost one load (and one checksum)
 * between them. Fill with PSEQ_PROBE_LOADER(reader). */
typedef struct pseq_probe_loader {
    pseq_reader_t *reader;
    size_t record;          /* the record `payload` holds, when `loaded` */
    int loaded;
    pseq_payload_t payload;
} pseq_probe_loader_t;
#define PSEQ_PROBE_LOADER(r) { (r), 0, 0, { NULL, 0, NULL } }

/* *probe gets the item's header and pixels; the pixels are borrowed until
 * the next get or pseq_probe_loader_release. On failure the reader's
 * message says why. */
pseq_result_t pseq_probe_loader_get(pseq_probe_loader_t *l, const pseq_probe_item_t *item, pseq_probe_t *probe);
/* Release what the loader holds (and let its pages go); it may be used again. */
void pseq_probe_loader_release(pseq_probe_loader_t *l);

/* A probe's pixels as floats, [height][width][channels]; `out` holds
 * width·height·channels floats (caller allocates). */
pseq_result_t pseq_probe_pixels_float(const pseq_probe_t *probe, float *out);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_PROBES_H */
