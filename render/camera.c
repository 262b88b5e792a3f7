/* camera.c — perspective and orthographic cameras (spec/scene.md §5). The
 * image plane spans the vertical field of view (or view height), square
 * pixels, x right and y down; pixel (x, y) covers [x, x+1)×[y, y+1). */
#include <math.h>

#include "libformat/util/vecmath.h"
#include "render_internal.h"

void camera_init(camera_t *c, const pseq_camera_desc_t *d)
{
    c->desc = *d;
    for (int i = 0; i < 3; i++)
        c->forward[i] = d->look_at[i] - d->position[i];
    pseq_normalize3(c->forward);
    pseq_cross3(c->forward, d->up, c->right);
    pseq_normalize3(c->right);
    pseq_cross3(c->right, c->forward, c->up);
    double aspect = (double)d->width / d->height;
    if (d->type == PSEQ_CAMERA_ORTHOGRAPHIC)
        c->half_h = d->view_height_m / 2;
    else
        c->half_h = tan(d->fov_deg * PSEQ_PI / 360);
    c->half_w = c->half_h * aspect;
}

void camera_ray(const camera_t *c, double px, double py, double o[3], double dir[3])
{
    double x = (2 * px / c->desc.width - 1) * c->half_w;
    double y = (1 - 2 * py / c->desc.height) * c->half_h;
    if (c->desc.type == PSEQ_CAMERA_ORTHOGRAPHIC) {
        for (int i = 0; i < 3; i++) {
            o[i] = c->desc.position[i] + x * c->right[i] + y * c->up[i];
            dir[i] = c->forward[i];
        }
        return;
    }
    for (int i = 0; i < 3; i++) {
        o[i] = c->desc.position[i];
        dir[i] = c->forward[i] + x * c->right[i] + y * c->up[i];
    }
    pseq_normalize3(dir);
}
