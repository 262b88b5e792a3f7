/* stage_scene.c — bench-render's stage (stage_scene.h). */
#include "stage_scene.h"

pseq_render_scene_t *stage_scene_new(uint32_t w, uint32_t h)
{
    pseq_render_scene_t *s = NULL;
    if (pseq_render_scene_new(&s) != PSEQ_OK)
        return NULL;
    pseq_material_t mats[3] = { { PSEQ_MATERIAL_DIFFUSE, { 0.7f, 0.7f, 0.7f }, 0 },
                                { PSEQ_MATERIAL_GLOSSY, { 0.9f, 0.8f, 0.5f }, 0.2f },
                                { PSEQ_MATERIAL_MIRROR, { 0.9f, 0.9f, 0.9f }, 0 } };
    uint32_t id[3];
    int bad = 0;
    for (int i = 0; i < 3; i++)
        bad |= pseq_render_scene_add_material(s, &mats[i], &id[i]) != PSEQ_OK;
    pseq_shape_t stage = { 0 };
    stage.type = PSEQ_SHAPE_RECTANGLE;
    stage.center[1] = -0.05;
    stage.half_u[0] = 0.1;
    stage.half_v[2] = 0.33;
    bad |= !bad && pseq_render_scene_add_object(s, &stage, NULL, id[0], NULL, 0, NULL) != PSEQ_OK;
    for (int k = 0; k < 3 && !bad; k++) {
        pseq_shape_t b = { 0 };
        b.type = PSEQ_SHAPE_SPHERE;
        b.center[1] = -0.01;
        b.center[2] = -0.2 + 0.2 * k;
        b.radius = 0.04;
        bad |= pseq_render_scene_add_object(s, &b, NULL, id[k], NULL, 0, NULL) != PSEQ_OK;
    }
    pseq_camera_desc_t cam = { PSEQ_CAMERA_PERSPECTIVE, { 0.45, 0.15, 0 }, { 0, -0.03, 0 }, { 0, 1, 0 }, 55, 0, w, h };
    bad |= !bad && pseq_render_scene_set_camera(s, &cam) != PSEQ_OK;
    if (bad) {
        pseq_render_scene_free(&s);
        return NULL;
    }
    return s;
}
