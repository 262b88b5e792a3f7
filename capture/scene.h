/* scene.h — the capture simulator's synthetic scene: a distant HDR
 * environment plus near-field parts (a projector shining stripes through a
 * grating, occluders, coloured walls) that make the light field vary along
 * the capture path, as in the paper's Fig. 9.
 *
 * The scene is a radiance field: pseq_scene_radiance(P, d) is the radiance
 * arriving at point P from direction d. The simulator images it through the
 * mirror sphere; a renderer uses the same function as ground truth ("lit by
 * the scene itself"). The scene file format and the shading model are in
 * spec/sim-scene.md.
 *
 * Frame and units: world frame, right-handed, +y up, metres; radiance in
 * linear RGB scene units. Directions need not be unit length (they are
 * normalised), but must be non-zero and finite.
 *
 * Threads: a loaded scene is immutable. Every query function is thread-safe,
 * deterministic and allocates nothing.
 */
#ifndef PSEQ_SCENE_H
#define PSEQ_SCENE_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct pseq_scene pseq_scene_t;

/* Load a scene file (JSON, spec/sim-scene.md). Relative file names inside
 * it (the environment EXR) resolve against the scene file's folder.
 * Returns PSEQ_OK and *scene (free with pseq_scene_free), or an error with
 * `message` ("FILE: problem", at most 512 bytes) naming the file and key:
 * PSEQ_ERR_IO (missing or unreadable file), PSEQ_ERR_CORRUPT (bad JSON, an
 * unknown key, a wrong value), PSEQ_ERR_LIMIT (an image or count too large),
 * PSEQ_ERR_OUT_OF_MEMORY. */
pseq_result_t pseq_scene_load(const char *path, pseq_scene_t **scene, char message[512]);

/* The same from JSON text in memory; `base_dir` resolves relative file
 * names (NULL: the current folder); `name` is used in messages. */
pseq_result_t pseq_scene_parse(const char *json_text, const char *base_dir, const char *name,
                               pseq_scene_t **scene, char message[512]);

/* Free a scene and set *scene to NULL; accepts NULL. */
void pseq_scene_free(pseq_scene_t **scene);

/* What a ray met first. */
enum {
    PSEQ_SCENE_HIT_ENVIRONMENT = 0, /* nothing near: the distant environment */
    PSEQ_SCENE_HIT_EMITTER = 1,     /* the projector's emitting face */
    PSEQ_SCENE_HIT_SURFACE = 2      /* a diffuse near-field surface (wall, occluder, grating, housing) */
};

typedef struct pseq_scene_hit {
    int what;          /* PSEQ_SCENE_HIT_* */
    double distance_m; /* along the unit direction; INFINITY for the environment */
    int object;        /* index of the scene object hit (file order), -1 for the environment */
} pseq_scene_hit_t;

/* Radiance arriving at `p` from direction `d`, i.e. leaving the first thing
 * the ray p + t·d (t > 0) meets, towards p: the emitter's radiance, a
 * diffuse surface's outgoing radiance (spec/sim-scene.md §4), or the
 * environment. `hit` may be NULL. */
void pseq_scene_trace(const pseq_scene_t *scene, const double p[3], const double d[3], float rgb[3],
                      pseq_scene_hit_t *hit);

/* pseq_scene_trace without the hit record. */
void pseq_scene_radiance(const pseq_scene_t *scene, const double p[3], const double d[3], float rgb[3]);

/* The distant environment alone, from direction `d` (what a ray that meets
 * nothing near returns). */
void pseq_scene_environment(const pseq_scene_t *scene, const double d[3], float rgb[3]);

/* An emitter (the projector's lamp): a one-sided rectangle of uniform
 * radiance, emitting into the half-space its normal points to. Its light
 * leaves the projector only through the grating's slits; for next-event
 * estimation sample a point s on the rectangle and call
 * pseq_scene_trace(P, s − P): it returns the radiance (0 where the grating,
 * the housing or an occluder blocks the way). */
typedef struct pseq_scene_emitter {
    double center[3];    /* world metres */
    double half_u[3];    /* half of one edge: corners are center ± half_u ± half_v */
    double half_v[3];
    double normal[3];    /* unit, the emitting side */
    double area_m2;
    float radiance[3];
} pseq_scene_emitter_t;

/* Number of emitters (0 or more). */
size_t pseq_scene_emitter_count(const pseq_scene_t *scene);
/* Emitter i (< count) into *e; PSEQ_ERR_INVALID_ARGUMENT otherwise. */
pseq_result_t pseq_scene_get_emitter(const pseq_scene_t *scene, size_t i, pseq_scene_emitter_t *e);

/* The capture path the scene was designed for (the file's "path"): from
 * `start` to `end` (world metres), along which the stripes vary. The
 * simulator follows it unless told otherwise. */
void pseq_scene_path(const pseq_scene_t *scene, double start[3], double end[3]);

/* The file's "name", or "" (borrowed until pseq_scene_free). */
const char *pseq_scene_name(const pseq_scene_t *scene);

/* Axis-aligned bounds of the near-field geometry (for placing objects or
 * cameras); the environment is at infinity. */
void pseq_scene_bounds(const pseq_scene_t *scene, double lo[3], double hi[3]);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_SCENE_H */
