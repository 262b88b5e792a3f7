/* sim_container.c — a simulation written as a container (see
 * sim_container.h; record order and keys: spec/simulator.md §5). */
#include "sim_container.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

typedef struct kv_builder {
    char *buf;
    size_t size, used;
    pseq_kv_t *items;
    size_t count, max;
} kv_builder_t;

static void put(kv_builder_t *b, const char *key, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void put(kv_builder_t *b, const char *key, const char *fmt, ...)
{
    size_t klen = strlen(key) + 1;
    if (b->count == b->max || b->used + klen + 2 > b->size)
        return;
    char *k = b->buf + b->used;
    memcpy(k, key, klen);
    char *v = k + klen;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(v, b->size - b->used - klen, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= b->size - b->used - klen)
        return; /* no room: leave the entry out rather than cut it */
    b->used += klen + (size_t)n + 1;
    b->items[b->count++] = (pseq_kv_t){ k, v };
}

static const char *band_name(uint32_t b)
{
    static const char *const names[] = { "mono", "red", "green", "blue" };
    return b < 4 ? names[b] : "?";
}

size_t pseq_sim_session_kv(const pseq_sim_t *sim, const pseq_sim_output_t *out, char *buf, size_t size,
                           pseq_kv_t *items, size_t max)
{
    kv_builder_t b = { buf, size, 0, items, 0, max };
    const pseq_rig_t *rig = pseq_sim_rig(sim);
    const pseq_sim_options_t *o = pseq_sim_options(sim);
    const pseq_sensor_config_t *sc = &rig->sensor;
    const sim_motion_t *m = pseq_sim_motion(sim);
    const char *scene_name = pseq_scene_name(pseq_sim_scene(sim));
    put(&b, "name", "%s", *scene_name ? scene_name : "simulated capture");
    put(&b, "date", "simulated");
    put(&b, "place", "synthetic scene %s", out->scene_path ? out->scene_path : "");
    put(&b, "rig", "%s: %u cameras, %ux%u, %u readouts, simulated", rig->name, rig->camera_count, sc->width,
        sc->height, sc->readout_count);
    put(&b, "operator", "pseq capture simulate");
    put(&b, "software", "%s", pseq_version_string());
    put(&b, "notes", "Simulated by pseq capture simulate (spec/simulator.md). Calibration records hold the true "
                     "calibration. Probe records flagged ground truth hold the noise-free radiance.");
    /* What the calibration records cannot hold: the simulation's own truth. */
    put(&b, "sim.raw_frames", "%s",
        out->raw_frame ? "sent as a raw camera stream (spec/raw-stream.md), not in this file" : "in this file");
    put(&b, "sim.seed", "%llu", (unsigned long long)o->seed);
    put(&b, "sim.frames", "%u", pseq_sim_frame_count(sim));
    put(&b, "sim.frame_time_s", "%.9g", pseq_sim_frame_time(sim));
    put(&b, "sim.row_time_s", "%.9g", pseq_sim_frame_time(sim) / sc->height);
    put(&b, "sim.integration_s", "%.9g", pseq_sim_timing(sim)->integration_s);
    put(&b, "sim.supersample", "%u", o->supersample);
    put(&b, "sim.noise", "%s", o->noise ? "on" : "off");
    put(&b, "sim.rolling_shutter", "%s", o->rolling_shutter ? "on" : "off");
    put(&b, "sim.path_start_m", "%.9g %.9g %.9g", m->start[0], m->start[1], m->start[2]);
    put(&b, "sim.path_direction", "%.9g %.9g %.9g", m->direction[0], m->direction[1], m->direction[2]);
    put(&b, "sim.path_length_m", "%.9g", m->length_m);
    put(&b, "sim.speed_variation", "%.9g", o->speed_variation);
    put(&b, "sim.roll_deg", "%.9g", o->roll_deg);
    put(&b, "sim.passes", "%u%s", m->passes, m->serpentine ? " serpentine" : "");
    put(&b, "sim.pass_spacing_m", "%.9g", m->pass_spacing_m);
    put(&b, "sim.wobble", "%.9g m %.9g deg", o->wobble_m, o->wobble_deg);
    put(&b, "sim.tracking_jitter_m", "%.9g", o->jitter_m);
    put(&b, "sim.tracking_jitter_deg", "%.9g", o->jitter_deg);
    put(&b, "sim.tracking_rate_hz", "%.9g", o->tracking_rate_hz);
    put(&b, "sim.sensor.electrons_per_dn", "%.9g", sc->noise.electrons_per_dn);
    put(&b, "sim.sensor.read_noise_dn", "%.9g", sc->noise.read_dn);
    put(&b, "sim.sensor.dark_offset_dn", "%.9g", sc->noise.dark_offset_dn);
    put(&b, "sim.sensor.dark_current_dn_s", "%.9g", sc->noise.dark_current_dn_s);
    put(&b, "sim.sensor.prnu", "%.9g", sc->noise.prnu);
    put(&b, "sim.sensor.pairs", "%u", sc->pair_count);
    for (uint32_t c = 0; c < rig->camera_count; c++) {
        char key[64];
        snprintf(key, sizeof key, "sim.camera.%u", c);
        put(&b, key, "%s band %s, sensitivity %.9g DN per radiance unit and second at gain 1",
            rig->cameras[c].name, band_name(rig->cameras[c].band), rig->cameras[c].sensitivity);
    }
    uint32_t tw, th;
    pseq_sim_truth_size(sim, &tw, &th);
    put(&b, "sim.truth",
        "%s%s%s", tw ? "latlong RGB world-frame probe per frame (camera none)" : "",
        tw && o->truth_sensor ? "; " : "",
        o->truth_sensor ? "per-camera radiance in the camera's image (mapping mirror-ball, see spec/simulator.md)" : "");
    return b.count;
}

size_t pseq_sim_provenance_kv(const pseq_sim_t *sim, const pseq_sim_output_t *out, char *buf, size_t size,
                              pseq_kv_t *items, size_t max)
{
    kv_builder_t b = { buf, size, 0, items, 0, max };
    const pseq_sim_options_t *o = pseq_sim_options(sim);
    put(&b, "tool", "pseq capture simulate");
    put(&b, "version", "%s", pseq_version_string());
    if (out->command)
        put(&b, "command", "%s", out->command);
    put(&b, "options", "frames=%u supersample=%u noise=%d seed=%llu rolling_shutter=%d stacks=%d truth_latlong=%d "
                       "truth_sensor=%d",
        pseq_sim_frame_count(sim), o->supersample, o->noise, (unsigned long long)o->seed, o->rolling_shutter,
        o->stacks, o->truth_latlong, o->truth_sensor);
    put(&b, "inputs", "scene %s; rig %s", out->scene_path ? out->scene_path : "-",
        out->rig_path ? out->rig_path : "built-in paper rig");
    return b.count;
}

static pseq_result_t fail(pseq_writer_t **w, const char *path, pseq_result_t rc, const char *what, char *message)
{
    const char *m = *w ? pseq_writer_message(*w) : "";
    snprintf(message, 512, "%s: %s%s%s", path, what, *m ? ": " : "", *m ? m : pseq_strerror(rc));
    pseq_writer_close(w); /* unfinished: removes the .partial file */
    return rc;
}

pseq_result_t pseq_sim_write_container(pseq_sim_t *sim, const char *path, const pseq_sim_output_t *out,
                                       char message[512])
{
    pseq_writer_t *w = NULL;
    pseq_result_t rc;
    char kvbuf[16384];
    pseq_kv_t kv[96];
    size_t n;
    const uint32_t cams = pseq_sim_camera_count(sim);
    if (!path && !out->raw_frame) {
        snprintf(message, 512, "nowhere to write to");
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
    if (path) {
        pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
        if (out->zstd_level)
            wo.zstd_level = out->zstd_level;
        if (out->no_compress)
            wo.codec = PSEQ_CODEC_NONE;
        if (out->overwrite)
            wo.flags |= PSEQ_WRITE_OVERWRITE;
        if ((rc = pseq_writer_open(&w, path, NULL, &wo)))
            return fail(&w, path, rc, "cannot create", message);
        n = pseq_sim_session_kv(sim, out, kvbuf, sizeof kvbuf, kv, 96);
        if ((rc = pseq_write_session(w, kv, n)))
            return fail(&w, path, rc, "session", message);
        for (uint32_t c = 0; c < cams; c++)
            if ((rc = pseq_write_camera(w, &pseq_sim_camera(sim, c)->camera)))
                return fail(&w, path, rc, "camera", message);
        for (uint32_t c = 0; c < cams; c++)
            if ((rc = pseq_write_calibration(w, &pseq_sim_camera(sim, c)->calibration)))
                return fail(&w, path, rc, "calibration", message);
    }

    const pseq_sim_options_t *o = pseq_sim_options(sim);
    const uint32_t frames = pseq_sim_frame_count(sim);
    for (uint32_t f = 0; f < frames; f++) {
        pseq_sim_frame_t *fr;
        if ((rc = pseq_sim_frame(sim, f, &fr))) {
            snprintf(message, 512, "frame %u: %s", f, pseq_strerror(rc));
            pseq_writer_close(&w);
            return rc;
        }
        if (w && fr->tracking_count && (rc = pseq_write_tracking(w, fr->tracking, fr->tracking_count)))
            return fail(&w, path, rc, "tracking", message);
        for (uint32_t c = 0; c < cams; c++) {
            if (out->raw_frame) {
                if ((rc = out->raw_frame(out->raw_user, &fr->raw[c], pseq_sim_camera(sim, c)->camera.band,
                                         message))) {
                    pseq_writer_close(&w);
                    return rc;
                }
            } else if ((rc = pseq_write_raw_frame(w, &fr->raw[c]))) {
                return fail(&w, path, rc, "raw frame", message);
            }
            if (w && o->stacks && (rc = pseq_write_exposure_stack(w, &fr->stack[c])))
                return fail(&w, path, rc, "exposure stack", message);
        }
        if (w && o->truth_latlong && (rc = pseq_write_probe(w, &fr->truth_latlong)))
            return fail(&w, path, rc, "truth probe", message);
        for (uint32_t c = 0; w && o->truth_sensor && c < cams; c++)
            if ((rc = pseq_write_probe(w, &fr->truth_sensor[c])))
                return fail(&w, path, rc, "truth probe", message);
        if (out->progress)
            out->progress(out->user, f + 1, frames);
    }
    if (!w)
        return PSEQ_OK;
    n = pseq_sim_provenance_kv(sim, out, kvbuf, sizeof kvbuf, kv, 96);
    if ((rc = pseq_write_provenance(w, kv, n)))
        return fail(&w, path, rc, "provenance", message);
    if ((rc = pseq_writer_finish(w)))
        return fail(&w, path, rc, "finish", message);
    pseq_writer_close(&w);
    return PSEQ_OK;
}
