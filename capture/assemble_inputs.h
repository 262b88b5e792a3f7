/* assemble_inputs.h — what assembly works from, gathered and checked before
 * a single pixel is touched: the three channels' cameras, every frame's raw
 * records (or its imported probe), the calibration that holds for it, the
 * instant it stands for and the rig's pose then. Every problem found here is
 * reported naming the frame, and nothing has been written yet. Internal to
 * assembly. */
#ifndef PSEQ_ASSEMBLE_INPUTS_H
#define PSEQ_ASSEMBLE_INPUTS_H

#include <stddef.h>
#include <stdint.h>

#include "pose.h"
#include "pseq_records.h"

#define ASM_NO_RECORD SIZE_MAX

/* What assembly needs of one calibration record (its payload stays unloaded). */
typedef struct asm_calibration {
    size_t record;
    uint32_t camera;
    int64_t valid_from;
    uint32_t width, height;
    pseq_sphere_view_t sphere;
    uint32_t reference_camera;
    double alignment[4];
    double window_us;  /* a row's integration window: the sum of the distinct exposure times */
} asm_calibration_t;

typedef struct asm_frame {
    int64_t frame;
    size_t raw[3];      /* raw frame records per channel (R, G, B), or ASM_NO_RECORD */
    size_t stack[3];    /* exposure stacks (Eq. 2 and Debevec–Malik only) */
    size_t probe;       /* an imported probe record, or ASM_NO_RECORD */
    int cal[3];         /* index into asm_inputs.cals, -1 if none */
    int64_t time_us;    /* reference camera's first-row start, or the probe's time */
    double t_ref_us;    /* the instant the probe stands for */
    double ref_row, first_row, last_row, row_time_us; /* rolling shutter (0 rows for imports) */
    pseq_pose_t pose;   /* at t_ref */
    double q_first[4], q_last[4]; /* orientation at the first and last rows on the sphere */
} asm_frame_t;

typedef struct asm_inputs {
    uint32_t camera[3];    /* camera id per channel (the same thrice for a mono rig) */
    int has_camera;        /* camera records were found */
    int reference;         /* channel whose rows time the probe */
    uint32_t row_width[3], row_height[3]; /* size of each channel's first frame */
    double row_time_us[3]; /* each camera's row time, from its first frame */
    size_t cal_count;
    asm_calibration_t *cals;
    size_t frame_count;
    asm_frame_t *frames;   /* in frame order */
    size_t imported;       /* frames that are imported probes */
    size_t superseded;     /* earlier assembly output (assembled probes, volumes, light tables) */
} asm_inputs_t;

/* Gather and check. `method` is PSEQ_HDR_* (stacks are required for Eq. 2
 * and Debevec–Malik). On failure `message` (512) says what is wrong, naming
 * the frame and camera where one is at fault. */
pseq_result_t asm_inputs_gather(pseq_reader_t *r, int method, asm_inputs_t *in, char message[512]);
void asm_inputs_free(asm_inputs_t *in);

/* True for records a new assembly replaces: volumes and assembled probes. */
int asm_superseded(const pseq_record_info_t *info, pseq_reader_t *r, size_t index);

/* Name of channel c ("red", "green", "blue"). */
const char *asm_channel_name(int c);

#endif /* PSEQ_ASSEMBLE_INPUTS_H */
