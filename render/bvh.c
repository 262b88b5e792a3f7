/* bvh.c — a bounding volume hierarchy over the renderer's primitives: binned
 * surface-area-heuristic build (Wald 2007, as in pbrt-v4's BVHAggregate),
 * depth-first node layout (left child follows its parent), ordered
 * traversal with a small stack. Deterministic: no threads, no timing. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "primitives.h"

#define BINS 12
#define LEAF_MAX 4
#define STACK 128

typedef struct item {
    double lo[3], hi[3], c[3];
    size_t index;
} item_t;

typedef struct builder {
    item_t *items;
    bvh_node_t *nodes;
    size_t node_count, node_cap;
    int failed;
} builder_t;

static double area(const double lo[3], const double hi[3])
{
    double x = hi[0] - lo[0], y = hi[1] - lo[1], z = hi[2] - lo[2];
    if (!(x >= 0 && y >= 0 && z >= 0))
        return 0;
    return 2 * (x * y + y * z + z * x);
}

static void grow(double lo[3], double hi[3], const double a[3], const double b[3])
{
    for (int i = 0; i < 3; i++) {
        lo[i] = fmin(lo[i], a[i]);
        hi[i] = fmax(hi[i], b[i]);
    }
}

static void empty(double lo[3], double hi[3])
{
    for (int i = 0; i < 3; i++) {
        lo[i] = INFINITY;
        hi[i] = -INFINITY;
    }
}

static size_t new_node(builder_t *b)
{
    if (b->node_count == b->node_cap) {
        size_t cap = b->node_cap ? 2 * b->node_cap : 64;
        bvh_node_t *n = realloc(b->nodes, cap * sizeof *n);
        if (!n) {
            b->failed = 1;
            return SIZE_MAX;
        }
        b->nodes = n;
        b->node_cap = cap;
    }
    memset(&b->nodes[b->node_count], 0, sizeof b->nodes[0]);
    return b->node_count++;
}

static int by_centroid(const void *pa, const void *pb, void *axis_ptr)
{
    const item_t *a = pa, *b = pb;
    int axis = *(const int *)axis_ptr;
    if (a->c[axis] < b->c[axis])
        return -1;
    if (a->c[axis] > b->c[axis])
        return 1;
    return a->index < b->index ? -1 : a->index > b->index;
}

/* Build the subtree of items [begin, end); returns its node or SIZE_MAX. */
static size_t build(builder_t *b, size_t begin, size_t end, int depth)
{
    size_t id = new_node(b);
    if (id == SIZE_MAX)
        return id;
    double lo[3], hi[3], clo[3], chi[3];
    empty(lo, hi);
    empty(clo, chi);
    for (size_t i = begin; i < end; i++) {
        grow(lo, hi, b->items[i].lo, b->items[i].hi);
        grow(clo, chi, b->items[i].c, b->items[i].c);
    }
    memcpy(b->nodes[id].lo, lo, sizeof lo);
    memcpy(b->nodes[id].hi, hi, sizeof hi);
    size_t n = end - begin;
    int axis = 0;
    for (int i = 1; i < 3; i++)
        if (chi[i] - clo[i] > chi[axis] - clo[axis])
            axis = i;
    double extent = chi[axis] - clo[axis];
    if (n <= LEAF_MAX || !(extent > 0) || depth >= STACK - 8) {
        if (n > 0xffff) /* degenerate: every centroid the same; split in halves */
            goto split_middle;
        b->nodes[id].first = (uint32_t)begin;
        b->nodes[id].count = (uint16_t)n;
        return id;
    }
    {
        /* binned SAH */
        size_t count[BINS] = { 0 };
        double blo[BINS][3], bhi[BINS][3];
        for (int k = 0; k < BINS; k++)
            empty(blo[k], bhi[k]);
        for (size_t i = begin; i < end; i++) {
            int k = (int)(BINS * (b->items[i].c[axis] - clo[axis]) / extent);
            k = k < 0 ? 0 : k >= BINS ? BINS - 1 : k;
            count[k]++;
            grow(blo[k], bhi[k], b->items[i].lo, b->items[i].hi);
        }
        double best = INFINITY;
        int split = -1;
        for (int s = 0; s < BINS - 1; s++) {
            double l0[3], l1[3], r0[3], r1[3];
            size_t nl = 0, nr = 0;
            empty(l0, l1);
            empty(r0, r1);
            for (int k = 0; k <= s; k++) {
                nl += count[k];
                grow(l0, l1, blo[k], bhi[k]);
            }
            for (int k = s + 1; k < BINS; k++) {
                nr += count[k];
                grow(r0, r1, blo[k], bhi[k]);
            }
            if (!nl || !nr)
                continue;
            double cost = nl * area(l0, l1) + nr * area(r0, r1);
            if (cost < best) {
                best = cost;
                split = s;
            }
        }
        double leaf_cost = n * area(lo, hi);
        if (split < 0 || (n <= 16 && best >= leaf_cost)) {
            if (n <= LEAF_MAX * 4) {
                b->nodes[id].first = (uint32_t)begin;
                b->nodes[id].count = (uint16_t)n;
                return id;
            }
            goto split_middle;
        }
        /* partition by bin */
        size_t i = begin, j = end;
        while (i < j) {
            int k = (int)(BINS * (b->items[i].c[axis] - clo[axis]) / extent);
            k = k < 0 ? 0 : k >= BINS ? BINS - 1 : k;
            if (k <= split) {
                i++;
            } else {
                item_t t = b->items[i];
                b->items[i] = b->items[--j];
                b->items[j] = t;
            }
        }
        if (i == begin || i == end)
            goto split_middle;
        b->nodes[id].axis = (uint16_t)axis;
        size_t left = build(b, begin, i, depth + 1);
        size_t right = build(b, i, end, depth + 1);
        if (left == SIZE_MAX || right == SIZE_MAX)
            return SIZE_MAX;
        b->nodes[id].first = (uint32_t)right;
        return id;
    }
split_middle:
    qsort_r(b->items + begin, n, sizeof *b->items, by_centroid, &axis);
    {
        size_t mid = begin + n / 2;
        b->nodes[id].axis = (uint16_t)axis;
        size_t left = build(b, begin, mid, depth + 1);
        size_t right = build(b, mid, end, depth + 1);
        if (left == SIZE_MAX || right == SIZE_MAX)
            return SIZE_MAX;
        b->nodes[id].first = (uint32_t)right;
        return id;
    }
}

int bvh_build(bvh_t *bv, prim_t *prims, size_t count)
{
    memset(bv, 0, sizeof *bv);
    builder_t b = { 0 };
    b.items = malloc(sizeof *b.items * (count ? count : 1));
    prim_t *ordered = malloc(sizeof *ordered * (count ? count : 1));
    if (!b.items || !ordered || count >= UINT32_MAX) {
        free(b.items);
        free(ordered);
        free(prims);
        return 0;
    }
    for (size_t i = 0; i < count; i++) {
        prim_bounds(&prims[i], b.items[i].lo, b.items[i].hi);
        for (int k = 0; k < 3; k++)
            b.items[i].c[k] = 0.5 * (b.items[i].lo[k] + b.items[i].hi[k]);
        b.items[i].index = i;
    }
    size_t root = build(&b, 0, count, 0);
    if (root == SIZE_MAX || b.failed) {
        free(b.items);
        free(b.nodes);
        free(ordered);
        free(prims);
        return 0;
    }
    for (size_t i = 0; i < count; i++)
        ordered[i] = prims[b.items[i].index];
    free(prims);
    free(b.items);
    bv->prims = ordered;
    bv->count = count;
    bv->nodes = b.nodes;
    bv->node_count = b.node_count;
    return 1;
}

void bvh_free(bvh_t *b)
{
    free(b->prims);
    free(b->nodes);
    memset(b, 0, sizeof *b);
}

/* Slab test: does the ray enter the box before tmax? */
static int box_hit(const bvh_node_t *n, const double o[3], const double inv[3], double tmax)
{
    double t0 = 0, t1 = tmax;
    for (int i = 0; i < 3; i++) {
        double a = (n->lo[i] - o[i]) * inv[i], b = (n->hi[i] - o[i]) * inv[i];
        if (a > b) {
            double x = a;
            a = b;
            b = x;
        }
        /* NaN (0·∞ for a ray in the slab's plane) leaves the interval alone */
        t0 = a > t0 ? a : t0;
        t1 = b < t1 ? b : t1;
        if (t0 > t1)
            return 0;
    }
    return 1;
}

static int traverse(const bvh_t *b, const double o[3], const double d[3], double tmax, hit_t *h, int any)
{
    if (!b->node_count)
        return 0;
    double inv[3] = { 1 / d[0], 1 / d[1], 1 / d[2] };
    int neg[3] = { d[0] < 0, d[1] < 0, d[2] < 0 };
    size_t stack[STACK];
    int top = 0, found = 0;
    size_t node = 0;
    hit_t tmp;
    for (;;) {
        const bvh_node_t *n = &b->nodes[node];
        if (box_hit(n, o, inv, tmax)) {
            if (n->count) {
                for (uint32_t i = 0; i < n->count; i++)
                    if (prim_intersect(&b->prims[n->first + i], o, d, tmax, &tmp)) {
                        if (any)
                            return 1;
                        found = 1;
                        tmax = tmp.t;
                        *h = tmp;
                        h->prim = n->first + i;
                    }
            } else {
                /* visit the near child first */
                size_t near = node + 1, far = n->first;
                if (neg[n->axis]) {
                    near = n->first;
                    far = node + 1;
                }
                if (top < STACK)
                    stack[top++] = far;
                node = near;
                continue;
            }
        }
        if (!top)
            break;
        node = stack[--top];
    }
    return found;
}

int bvh_intersect(const bvh_t *b, const double o[3], const double d[3], double tmax, hit_t *h)
{
    return traverse(b, o, d, tmax, h, 0);
}

int bvh_occluded(const bvh_t *b, const double o[3], const double d[3], double tmax)
{
    hit_t h;
    return traverse(b, o, d, tmax, &h, 1);
}
