/* sim_container.h — writing a simulation as a container: session, cameras,
 * true calibration, then per frame tracking, raw frames, optional exposure
 * stacks and the ground-truth probes, and a provenance record
 * (spec/simulator.md §5). */
#ifndef PSEQ_SIM_CONTAINER_H
#define PSEQ_SIM_CONTAINER_H

#include "simulate.h"

typedef struct pseq_sim_output {
    const char *scene_path;  /* for the session and provenance */
    const char *rig_path;    /* NULL: the paper's rig */
    const char *command;     /* the command line, for provenance */
    int zstd_level;          /* 0: the writer's default (1) */
    int overwrite;           /* replace an existing file */
    int no_compress;         /* store records uncompressed */
    void (*progress)(void *user, uint32_t done, uint32_t total); /* after each frame; may be NULL */
    void *user;
    /* When set, raw frames go here instead of into the container (the raw
     * stream, spec/raw-stream.md); a failure ends the run with its code,
     * `message` (512) saying why. */
    pseq_result_t (*raw_frame)(void *user, const pseq_raw_frame_t *frame, uint32_t band, char *message);
    void *raw_user;
} pseq_sim_output_t;

/* Simulate every frame into a new container at `path` (written as
 * path.partial, renamed when complete; nothing is left on failure). With
 * out->raw_frame, `path` may be NULL: then only the raw frames are
 * produced. `message` (512) names the file on failure. */
pseq_result_t pseq_sim_write_container(pseq_sim_t *sim, const char *path, const pseq_sim_output_t *out,
                                       char message[512]);

/* The session and provenance key/values describing a simulation, written
 * into `buf` (at least 8 KiB) and `items` (at least 64); returns the counts.
 * Shared with the raw-stream output so both describe runs alike. */
size_t pseq_sim_session_kv(const pseq_sim_t *sim, const pseq_sim_output_t *out, char *buf, size_t size,
                           pseq_kv_t *items, size_t max);
size_t pseq_sim_provenance_kv(const pseq_sim_t *sim, const pseq_sim_output_t *out, char *buf, size_t size,
                              pseq_kv_t *items, size_t max);

#endif /* PSEQ_SIM_CONTAINER_H */
