/* pseq_render.h — a small physically based path tracer for synthetic
 * objects lit by a light (pseq_light.h): a probe volume through
 * environment1D, or any radiance field. What the scene file of `pseq render`
 * describes (spec/scene.md) is built through this API.
 *
 * Units: metres; radiance in the light's linear units; pixels hold radiance
 * (the estimate of the radiance reaching the camera through each pixel).
 *
 * Ownership: the scene copies everything it is given except the light,
 * which the caller keeps alive during pseq_render_frame. A scene is
 * immutable while frames render; pseq_render_frame may run concurrently on
 * one scene.
 */
#ifndef PSEQ_RENDER_H
#define PSEQ_RENDER_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "pseq_light.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct pseq_render_scene pseq_render_scene_t;

pseq_result_t pseq_render_scene_new(pseq_render_scene_t **s);
void pseq_render_scene_free(pseq_render_scene_t **s);

/* ---- materials (spec/scene.md §4) ---- */
enum {
    PSEQ_MATERIAL_DIFFUSE = 0, /* Lambertian: f = color/π */
    PSEQ_MATERIAL_MIRROR = 1,  /* perfect specular reflection scaled by color */
    PSEQ_MATERIAL_GLOSSY = 2   /* GGX microfacet reflection, Smith height-correlated shadowing,
                                  Schlick Fresnel with F0 = color */
};
typedef struct pseq_material {
    int type;
    float color[3];  /* each in [0, 1]: energy is never created */
    float roughness; /* glossy: GGX α in (0, 1] */
} pseq_material_t;
/* PSEQ_ERR_INVALID_ARGUMENT for a colour outside [0,1] or a bad roughness. */
pseq_result_t pseq_render_scene_add_material(pseq_render_scene_t *s, const pseq_material_t *m, uint32_t *id);

/* ---- shapes, in object space (spec/scene.md §3) ---- */
enum {
    PSEQ_SHAPE_SPHERE = 0,    /* center, radius */
    PSEQ_SHAPE_RECTANGLE = 1, /* center, half_u, half_v (perpendicular): a two-sided parallelogram */
    PSEQ_SHAPE_BOX = 2,       /* center, half_size: axis-aligned in object space */
    PSEQ_SHAPE_CYLINDER = 3,  /* center of the base disc, unit axis, radius, height, caps */
    PSEQ_SHAPE_MESH = 4       /* triangles */
};
typedef struct pseq_shape {
    int type;
    double center[3];
    double radius;
    double half_u[3], half_v[3];
    double half_size[3];
    double axis[3];
    double height;
    int caps;                  /* cylinder: closed by two discs */
    const float *vertices;     /* mesh: [vertex_count][3] */
    const float *normals;      /* mesh: [vertex_count][3] shading normals, or NULL */
    size_t vertex_count;
    const uint32_t *triangles; /* mesh: [triangle_count][3] vertex indices */
    size_t triangle_count;
} pseq_shape_t;

/* A triangle mesh read from a Wavefront OBJ file (spec/scene.md §3.5). */
typedef struct pseq_mesh {
    float *vertices;     /* [vertex_count][3] */
    float *normals;      /* [vertex_count][3], or NULL when the file has none */
    uint32_t *triangles; /* [triangle_count][3] */
    size_t vertex_count, triangle_count;
} pseq_mesh_t;
/* Load `path`; on failure `message` (256 bytes) names the file and line.
 * PSEQ_ERR_IO, PSEQ_ERR_CORRUPT, PSEQ_ERR_OUT_OF_MEMORY. Free with pseq_mesh_free. */
pseq_result_t pseq_obj_load(const char *path, pseq_mesh_t *mesh, char message[256]);
void pseq_mesh_free(pseq_mesh_t *mesh);

/* Piecewise-linear translation over frames, held before the first key and
 * after the last: "moved along the path". Keys in increasing frame order. */
typedef struct pseq_motion_key {
    int64_t frame;
    double translate[3];
} pseq_motion_key_t;

/* Add an object: `shape` placed by the affine `transform` (row-major 3×4,
 * x' = M·x + t with t in column 3; NULL for identity), then translated by
 * its motion at each frame. Spheres and cylinders need a similarity
 * (uniform scale). Returns PSEQ_ERR_INVALID_ARGUMENT for a degenerate shape,
 * a bad index or transform, unsorted keys. */
pseq_result_t pseq_render_scene_add_object(pseq_render_scene_t *s, const pseq_shape_t *shape,
                                           const double transform[12], uint32_t material,
                                           const pseq_motion_key_t *keys, size_t key_count, uint32_t *id);
/* World bounds of object `id` at `frame`. */
pseq_result_t pseq_render_scene_object_bounds(const pseq_render_scene_t *s, uint32_t id, int64_t frame,
                                              double lo[3], double hi[3]);

/* ---- camera (spec/scene.md §5) ---- */
enum { PSEQ_CAMERA_PERSPECTIVE = 0, PSEQ_CAMERA_ORTHOGRAPHIC = 1 };
typedef struct pseq_camera_desc {
    int type;
    double position[3], look_at[3], up[3];
    double fov_deg;       /* perspective: vertical field of view, (0, 180) */
    double view_height_m; /* orthographic: height of the view, > 0 */
    uint32_t width, height;
} pseq_camera_desc_t;
pseq_result_t pseq_render_scene_set_camera(pseq_render_scene_t *s, const pseq_camera_desc_t *c);

/* ---- what primary rays that meet nothing show ---- */
enum {
    PSEQ_BACKPLATE_NONE = 0,        /* transparent black (alpha 0) */
    PSEQ_BACKPLATE_ENVIRONMENT = 1, /* the light seen from the camera */
    PSEQ_BACKPLATE_IMAGE = 2        /* an RGB image stretched over the frame */
};
/* `pixels` [height][width][3] is copied. */
pseq_result_t pseq_render_scene_set_backplate(pseq_render_scene_t *s, int type, const float *pixels,
                                              uint32_t width, uint32_t height);

/* ---- rendering ---- */
typedef struct pseq_render_options {
    size_t size;          /* sizeof(pseq_render_options_t) */
    uint32_t samples;     /* per pixel, ≥ 1 */
    uint32_t max_depth;   /* path vertices after the camera, ≥ 1 (1: direct light only) */
    uint64_t seed;
    int threads;          /* ≥ 1 */
    uint32_t x0, y0, x1, y1; /* region [x0,x1)×[y0,y1) of the camera image; all 0: the whole image */
    /* Called now and then from one thread at a time with tiles done/total. */
    void (*progress)(void *user, uint64_t done, uint64_t total);
    void *progress_user;
    /* Set to non-zero from any thread to stop early (the result is then incomplete). */
    const volatile int *cancel;
} pseq_render_options_t;
#define PSEQ_RENDER_OPTIONS { sizeof(pseq_render_options_t), 16, 5, 1, 1, 0, 0, 0, 0, NULL, NULL, NULL }

/* Render `frame` into `rgba` ([y1−y0][x1−x0][4] floats, caller allocates):
 * radiance in RGB and coverage (the fraction of camera samples that met an
 * object) in A. Every pixel depends only on the scene, the light, the frame,
 * the seed, its coordinates and the sample count, never on the region, the
 * thread count or timing, so regions assemble bit-exactly into the whole
 * image. PSEQ_ERR_INVALID_ARGUMENT for bad options or no camera,
 * PSEQ_ERR_STATE if cancelled. */
pseq_result_t pseq_render_frame(const pseq_render_scene_t *s, int64_t frame, const pseq_light_t *light,
                                const pseq_render_options_t *options, float *rgba);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_RENDER_H */
