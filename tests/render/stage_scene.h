/* stage_scene.h — the scene bench-render times and test-lookup-queue
 * renders: a diffuse stage along the path (z in ±0.33 m) with a diffuse, a
 * glossy and a mirror ball on it, seen from the side. One copy for both. */
#ifndef STAGE_SCENE_H
#define STAGE_SCENE_H

#include <stdint.h>

#include "render/pseq_render.h"

/* A new scene (free with pseq_render_scene_free) with a w×h perspective
 * camera, or NULL when the renderer refuses a part of it. */
pseq_render_scene_t *stage_scene_new(uint32_t w, uint32_t h);

#endif /* STAGE_SCENE_H */
