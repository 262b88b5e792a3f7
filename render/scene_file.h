/* scene_file.h — the scene file of `pseq render` (spec/scene.md): strict
 * JSON read with jansson into a renderer scene, an opened probe volume and
 * the render settings. Every problem is one message naming the scene file
 * and the key ("scene.json: objects[2].radius: ..."). */
#ifndef PSEQ_TOOLS_SCENE_FILE_H
#define PSEQ_TOOLS_SCENE_FILE_H

#include <limits.h>
#include <stdint.h>

#include "pseq_env.h"
#include "pseq_env3d.h"
#include "pseq_env_light.h"
#include "pseq_render.h"
#include "render_output.h"

typedef struct scene_file {
    char path[PATH_MAX];
    uint64_t bytes_hash;         /* XXH3-64 of the file's bytes: which scene a band was rendered from */
    pseq_render_scene_t *scene;
    pseq_env_volume_t *volume;   /* the light's volume, opened (mapped) */
    pseq_env1d_config_t light;   /* mode, probe, placement, intensity */
    pseq_env3d_t *lightfield;    /* mode "lightfield": environment3D over the file's probe set, whose
                                    volume view `volume` is (kind 13); light.mode is then reprojected,
                                    for the tables' placement and source aiming */
    int probe_near_object;       /* single mode: object index whose centre picks the probe per frame, or -1 */
    int probe_near_look_at;      /* single mode with neither probe nor near given */
    pseq_camera_desc_t camera;
    uint32_t light_tables;       /* most direction tables along the axis */
    int light_sources;           /* triangulate compact sources */
    pseq_render_options_t render;
    int64_t frame_first, frame_last;
    double exposure;             /* stops, for the PNG */
    int tonemap;                 /* TONEMAP_* */
    char output[PATH_MAX];       /* EXR path ("" when none given) */
    char **object_names;         /* [object_count] ("" for unnamed), owned */
    size_t object_count;
    char **inputs;               /* [input_count] every file the scene reads (container, meshes, backplate), owned */
    size_t input_count;
} scene_file_t;

/* The light of one frame: the lookup (single mode picks its probe from the
 * frame's object position or the camera's look_at) and its sampled light,
 * tables built on `threads`. Returns 0 or -1 with `message` (512). */
int scene_file_frame_light(const scene_file_t *sf, int64_t frame, int threads, pseq_env1d_t **e, pseq_env_light_t **l,
                           char message[512]);

/* Read and check `path`, open its light's container and mesh files.
 * Returns 0, or -1 with `message` (512 bytes) naming the file and key.
 * `mode_override` (NULL or a mode name) replaces the file's light mode
 * before anything is checked against it. */
int scene_file_load(const char *path, const char *mode_override, scene_file_t *sf, char message[512]);
void scene_file_free(scene_file_t *sf);

#endif /* PSEQ_TOOLS_SCENE_FILE_H */
