/* assemble_epoch.h — what assembly derives from one calibration set (the
 * three channels' calibration records in force for a frame, or the shape of
 * an imported probe): the shading tables and the first-stage resampling
 * table. Built on first use and kept in a small cache shared by the worker
 * threads, so memory holds a bounded number of them however often
 * calibration changes. Internal to assembly. */
#ifndef PSEQ_ASSEMBLE_EPOCH_H
#define PSEQ_ASSEMBLE_EPOCH_H

#include <pthread.h>
#include <stdint.h>

#include "assemble_inputs.h"
#include "hdr.h"
#include "rig_cube.h"

#define ASM_EPOCH_CACHE 2

typedef struct asm_epoch {
    int valid;
    int key[3];           /* calibration indices (raw frames) */
    uint32_t probe_key[3];/* mapping, width, height of an imported probe; 0 for raw frames */
    pseq_payload_t payload[3];
    pseq_calibration_t cal[3];
    pseq_shading_t shading[3];
    pseq_probe_source_t source[3];
    pseq_rig_cube_t cube;
    int users;
    uint64_t last_used;
} asm_epoch_t;

typedef struct asm_epoch_cache {
    pthread_mutex_t lock;
    pthread_cond_t changed;
    pseq_reader_t *reader;   /* loads calibration payloads (used under the lock) */
    const asm_inputs_t *inputs;
    uint32_t cube_size;
    int threads;
    uint64_t clock;
    double build_seconds;    /* spent building tables (the other threads wait meanwhile) */
    asm_epoch_t slots[ASM_EPOCH_CACHE];
} asm_epoch_cache_t;

pseq_result_t asm_epoch_cache_init(asm_epoch_cache_t *c, const char *path, const asm_inputs_t *in,
                                   uint32_t cube_size, int threads, char message[512]);
void asm_epoch_cache_free(asm_epoch_cache_t *c);

/* The epoch of frame `f` (whose imported probe, if any, is `probe`), built if
 * need be; hold it until asm_epoch_release. On failure `message` names the
 * frame. */
pseq_result_t asm_epoch_acquire(asm_epoch_cache_t *c, const asm_frame_t *f, const pseq_probe_t *probe,
                                asm_epoch_t **epoch, char message[512]);
void asm_epoch_release(asm_epoch_cache_t *c, asm_epoch_t *epoch);

#endif /* PSEQ_ASSEMBLE_EPOCH_H */
