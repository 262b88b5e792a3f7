/* render_internal.h — what the renderer's files share: the scene as given,
 * one frame's world geometry, the camera and the path integrator.
 * Private to render/. */
#ifndef PSEQ_RENDER_INTERNAL_H
#define PSEQ_RENDER_INTERNAL_H

#include "lookup_queue.h"
#include "primitives.h"
#include "pseq_render.h"
#include "sampler.h"

typedef struct object {
    pseq_shape_t shape; /* mesh arrays owned below */
    float *vertices, *normals;
    uint32_t *triangles;
    double m[12];       /* object → world, row-major 3×4 */
    double scale;       /* uniform scale of m (spheres, cylinders) */
    uint32_t material;
    pseq_motion_key_t *keys;
    size_t key_count;
} object_t;

struct pseq_render_scene {
    pseq_material_t *materials;
    size_t material_count;
    object_t *objects;
    size_t object_count;
    int has_camera;
    pseq_camera_desc_t camera;
    int backplate;
    float *backplate_pixels;
    uint32_t backplate_width, backplate_height;
};

/* One frame's world-space geometry. */
typedef struct frame_geometry {
    bvh_t bvh;
    float *normals; /* world shading normals of mesh triangles, [3 per triangle][3] */
} frame_geometry_t;

/* Build and free the geometry of `frame`; 0 when out of memory. */
int frame_geometry_build(const pseq_render_scene_t *s, int64_t frame, frame_geometry_t *g);
void frame_geometry_free(frame_geometry_t *g);
/* The translation of object o at frame f (motion keys, held at the ends). */
void object_motion(const object_t *o, int64_t frame, double t[3]);

/* Camera ray through continuous image position (px, py) (pixels, y down). */
typedef struct camera {
    pseq_camera_desc_t desc;
    double forward[3], right[3], up[3];
    double half_w, half_h; /* perspective: tangents; orthographic: metres */
} camera_t;
void camera_init(camera_t *c, const pseq_camera_desc_t *d);
void camera_ray(const camera_t *c, double px, double py, double o[3], double dir[3]);

/* One path from o along unit d. Returns 1 if the camera ray met an object;
 * otherwise leaves rgb untouched (the caller shows the backplate). With a
 * queue, the light's lookups are queued there instead (lookup_queue.h),
 * rgb holding the rest (nothing, today); the queue needs room for max_depth + 1. */
typedef struct integrator {
    const pseq_render_scene_t *scene;
    const frame_geometry_t *geometry;
    const pseq_light_t *light;
    uint32_t max_depth;
} integrator_t;
int integrate_path(const integrator_t *it, const double o[3], const double d[3], sampler_t *smp, double rgb[3],
                   lookup_queue_t *queue);

#endif /* PSEQ_RENDER_INTERNAL_H */
