/* primitives.h — the renderer's world-space primitives, their ray
 * intersections, and the bounding volume hierarchy over them. Private to
 * render/. Shapes of the scene API become these primitives per frame: a box
 * six parallelograms, a cylinder a tube and two discs, a mesh triangles. */
#ifndef PSEQ_RENDER_GEOMETRY_H
#define PSEQ_RENDER_GEOMETRY_H

#include <stddef.h>
#include <stdint.h>

enum { PRIM_SPHERE, PRIM_TRIANGLE, PRIM_PARALLELOGRAM, PRIM_TUBE, PRIM_DISC };

typedef struct prim {
    int type;
    uint32_t material;
    uint32_t object;
    double p[3];          /* sphere/parallelogram/disc centre; triangle v0; tube base centre */
    double u[3], v[3];    /* triangle edges v1−v0, v2−v0; parallelogram half edges;
                             tube unit axis in u; disc unit normal in u */
    double r, h;          /* sphere/tube/disc radius; tube height */
    const float *normals; /* triangle: shading normals of its 3 vertices ([3][3]), or NULL */
} prim_t;

typedef struct hit {
    double t;
    size_t prim;
    double b1, b2; /* triangle barycentrics of v1 and v2 */
} hit_t;

/* The surface at a hit: position, unit geometric normal (as the primitive
 * defines it, not yet facing the ray), unit shading normal. */
typedef struct surface {
    double p[3];
    double ng[3];
    double ns[3];
    uint32_t material;
} surface_t;

/* Nearest intersection with t in (0, tmax); returns 1 and fills *h. */
int prim_intersect(const prim_t *pr, const double o[3], const double d[3], double tmax, hit_t *h);
void prim_bounds(const prim_t *pr, double lo[3], double hi[3]);
void prim_surface(const prim_t *pr, const hit_t *h, const double o[3], const double d[3], surface_t *s);

typedef struct bvh_node {
    double lo[3], hi[3];
    uint32_t first; /* leaf: first primitive index; inner: right child */
    uint16_t count; /* leaf: primitives (> 0); inner: 0 */
    uint16_t axis;
} bvh_node_t;

typedef struct bvh {
    prim_t *prims; /* reordered for the leaves */
    size_t count;
    bvh_node_t *nodes;
    size_t node_count;
} bvh_t;

/* Build over `prims` (taken over: freed by bvh_free). 0 when out of memory. */
int bvh_build(bvh_t *b, prim_t *prims, size_t count);
void bvh_free(bvh_t *b);
/* Nearest hit with t in (0, tmax). */
int bvh_intersect(const bvh_t *b, const double o[3], const double d[3], double tmax, hit_t *h);
/* Any hit with t in (0, tmax): shadow rays. */
int bvh_occluded(const bvh_t *b, const double o[3], const double d[3], double tmax);

#endif /* PSEQ_RENDER_GEOMETRY_H */
