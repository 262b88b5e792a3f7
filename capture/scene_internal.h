/* scene_internal.h — the loaded form of a simulator scene, shared by the
 * loader (scene_load.c), the environment (scene_env.c) and the tracer
 * (scene.c). Not installed. Model: spec/sim-scene.md. */
#ifndef PSEQ_SCENE_INTERNAL_H
#define PSEQ_SCENE_INTERNAL_H

#include "scene.h"

enum { SCENE_RECT = 0, SCENE_BOX = 1, SCENE_SPHERE = 2, SCENE_PROJECTOR = 3 };

/* A projector in its own frame (spec/sim-scene.md §3.6): a = aim, b = bars,
 * c = a × b; local (α, β, γ) are offsets from `position` along (c, b, a). */
typedef struct scene_projector {
    double position[3];
    double a[3], b[3], c[3];
    double emitter_half[2];  /* along c, along b */
    float radiance[3];
    double distance;         /* D: emitter plane to grating plane */
    double grating_half[2];  /* along c, along b */
    double period, open_fraction, phase;
    double depth;            /* the housing's back at γ = −depth */
    float grating_albedo[3], housing_albedo[3];
} scene_projector_t;

typedef struct scene_object {
    int type;
    char name[64];
    float albedo[3];
    union {
        struct {
            double center[3], u[3], v[3], normal[3];
            double uu, vv; /* |u|², |v|² */
        } rect;
        struct {
            double lo[3], hi[3];
        } box;
        struct {
            double center[3], radius;
        } sphere;
        scene_projector_t projector;
    } g;
} scene_object_t;

typedef struct scene_environment {
    uint32_t width, height; /* 0 for a uniform colour */
    float *pixels;          /* RGB, scaled, clamped ≥ 0 */
    float color[3];         /* uniform environment */
    double cos_rot, sin_rot; /* R_y(−rotate) applied to a lookup direction */
    double sh[9][3];        /* order-2 SH irradiance coefficients, pre-convolved (Â_l folded in) */
} scene_environment_t;

struct pseq_scene {
    char name[128];
    scene_environment_t env;
    double path_start[3], path_end[3];
    size_t count;
    scene_object_t *objects;
    double lo[3], hi[3];
};

/* scene_env.c */
void scene_env_lookup(const scene_environment_t *env, const double d[3], float rgb[3]);
void scene_env_irradiance(const scene_environment_t *env, const double n[3], float rgb[3]);
/* Fill env->sh from the pixels or the colour (after scale and rotation are set). */
void scene_env_project_sh(scene_environment_t *env);

#endif /* PSEQ_SCENE_INTERNAL_H */
