/* exr_writer.c — probes to OpenEXR through OpenEXR's C core (pseq_exr.h).
 * Orientation of latlong maps: OpenEXR's ImfEnvmap.h (y up, +z at the
 * centre column, +x a quarter in from the left), which is what probeseq's
 * latlong mapping means (spec/conventions.md), so pixels go out unchanged. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <openexr.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "pseq_exr.h"
#include "pseq_mapping.h"
#include "libformat/util/parallel.h"
#include "libformat/util/vecmath.h"
#include "pseq_output.h"


struct pseq_exr_writer {
    exr_context_t ctx;
    char *path;
    pseq_output_t out;  /* the temporary file and its renaming into place (pseq_output.h) */
    int fd;             /* out.tmp, written through write_stream; -1 when closed */
    pseq_exr_options_t opt;
    size_t count;       /* parts */
    pseq_probe_t *parts;
    size_t next_part;   /* the part write_part expects */
    int finished, failed;
    char message[PSEQ_MESSAGE_SIZE];
};

static const char *const compression_names[] = { "none", "rle", "zips", "zip", "piz",
                                                 "pxr24", "b44", "b44a", "dwaa", "dwab" };

const char *pseq_exr_compression_name(int c)
{
    return c >= 0 && c <= PSEQ_EXR_DWAB ? compression_names[c] : NULL;
}

pseq_result_t pseq_exr_compression_from_name(const char *name, int *c)
{
    for (int k = 0; k <= PSEQ_EXR_DWAB; k++)
        if (name && strcmp(name, compression_names[k]) == 0) {
            *c = k;
            return PSEQ_OK;
        }
    return PSEQ_ERR_UNSUPPORTED;
}

/* OpenEXR reports errors through a callback on the thread that met them:
 * each thread points this at the buffer that should receive them. */
static _Thread_local char *exr_message_target;

static void on_exr_error(exr_const_context_t ctx, exr_result_t code, const char *msg)
{
    (void)ctx;
    if (exr_message_target && !exr_message_target[0])
        snprintf(exr_message_target, PSEQ_MESSAGE_SIZE, "%s (%s)", msg ? msg : "", exr_get_error_code_as_string(code));
}

static pseq_result_t fail(pseq_exr_writer_t *w, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static pseq_result_t fail(pseq_exr_writer_t *w, pseq_result_t code, const char *fmt, ...)
{
    int n = snprintf(w->message, sizeof w->message, "%s: ", w->path ? w->path : "(no path)");
    if (n < 0 || (size_t)n >= sizeof w->message)
        n = 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(w->message + n, sizeof w->message - (size_t)n, fmt, ap);
    va_end(ap);
    w->failed = 1;
    return code;
}

/* An OpenEXR failure, with the library's own words when it gave any. */
static pseq_result_t fail_exr(pseq_exr_writer_t *w, exr_result_t rv, const char *what, const char *said)
{
    return fail(w, rv == EXR_ERR_OUT_OF_MEMORY ? PSEQ_ERR_OUT_OF_MEMORY : PSEQ_ERR_IO, "OpenEXR %s: %s", what,
                said && *said ? said : exr_get_default_error_message(rv));
}

static char *dup_string(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

/* ---- attributes ---- */

static exr_result_t set_probe_attributes(exr_context_t ctx, int part, const pseq_probe_t *p, const char *comments)
{
    exr_result_t rv = EXR_ERR_SUCCESS;
    if (p->mapping == PSEQ_MAP_LATLONG)
        rv = exr_attr_set_envmap(ctx, part, "envmap", EXR_ENVMAP_LATLONG);
    const char *mapping = pseq_mapping_name(p->mapping);
    if (!rv && mapping)
        rv = exr_attr_set_string(ctx, part, "pseq:mapping", mapping);
    if (!rv && p->frame != PSEQ_NO_FRAME)
        rv = (p->frame >= INT32_MIN && p->frame <= INT32_MAX)
                 ? exr_attr_set_int(ctx, part, "pseq:frame", (int32_t)p->frame)
                 : exr_attr_set_double(ctx, part, "pseq:frame", (double)p->frame);
    if (!rv)
        rv = exr_attr_set_double(ctx, part, "pseq:timeUs", (double)p->time_us);
    exr_attr_v3d_t pos = { .x = p->position[0], .y = p->position[1], .z = p->position[2] };
    if (!rv)
        rv = exr_attr_set_v3d(ctx, part, "pseq:position", &pos);
    /* R rotates rig directions into world ones (column vectors). Imath
     * multiplies row vectors from the left, so its matrix is R transposed. */
    double q[4] = { p->orientation[0], p->orientation[1], p->orientation[2], p->orientation[3] };
    pseq_quat_normalize(q);
    double r[9];
    pseq_quat_to_matrix(q, r);
    exr_attr_m33d_t m33;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m33.m[3 * i + j] = r[3 * j + i];
    if (!rv)
        rv = exr_attr_set_m33d(ctx, part, "pseq:rigToWorld", &m33);
    /* worldToCamera (row vectors): p_rig = (p_world - t)·R, so the 3×3 block
     * is R itself and the last row is -t·R. */
    exr_attr_m44f_t m44 = { { 0 } };
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m44.m[4 * i + j] = (float)r[3 * i + j];
    for (int j = 0; j < 3; j++)
        m44.m[12 + j] = (float)-(p->position[0] * r[j] + p->position[1] * r[3 + j] + p->position[2] * r[6 + j]);
    m44.m[15] = 1.0f;
    if (!rv)
        rv = exr_attr_set_m44f(ctx, part, "worldToCamera", &m44);
    if (!rv && isfinite(p->axis_z))
        rv = exr_attr_set_double(ctx, part, "pseq:axisZ", p->axis_z);
    if (!rv && p->camera != PSEQ_NO_CAMERA)
        rv = exr_attr_set_int(ctx, part, "pseq:camera", (int32_t)p->camera);
    if (!rv && (p->flags & PSEQ_PROBE_GROUND_TRUTH))
        rv = exr_attr_set_int(ctx, part, "pseq:groundTruth", 1);
    if (!rv && comments && *comments)
        rv = exr_attr_set_string(ctx, part, "comments", comments);
    return rv;
}

static const char *const rgba_names[4] = { "R", "G", "B", "A" };

static const char *channel_name(uint32_t channels, uint32_t c)
{
    return channels == 1 ? "Y" : rgba_names[c];
}

static int channel_index(uint32_t channels, const char *name)
{
    for (uint32_t c = 0; c < channels; c++)
        if (strcmp(channel_name(channels, c), name) == 0)
            return (int)c;
    return -1;
}

/* ---- the file ---- */

/* OpenEXR's own file stream closes without looking at close(2)'s result,
 * where a full disk or a failed write-back shows last (NFS, quotas); so the
 * writer owns the descriptor and gives OpenEXR this write function. */
static int64_t write_stream(exr_const_context_t ctx, void *user, const void *buffer, uint64_t size, uint64_t offset,
                            exr_stream_error_func_ptr_t error_cb)
{
    const pseq_exr_writer_t *w = user;
    const char *p = buffer;
    uint64_t done = 0;
    while (done < size) {
        ssize_t got = pwrite(w->fd, p + done, (size_t)(size - done), (off_t)(offset + done));
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0) {
            error_cb(ctx, EXR_ERR_WRITE_IO, "%s", got < 0 ? strerror(errno) : "short write");
            return -1;
        }
        done += (uint64_t)got;
    }
    return (int64_t)done;
}

/* Close the temporary file; 0, or -1 with errno set. */
static int close_file(pseq_exr_writer_t *w)
{
    int rc = w->fd >= 0 ? close(w->fd) : 0;
    w->fd = -1;
    return rc;
}

/* ---- open ---- */

pseq_result_t pseq_exr_open(pseq_exr_writer_t **out, const char *path, const pseq_probe_t *parts,
                            const char *const *names, size_t count, const pseq_exr_options_t *options)
{
    if (!out)
        return PSEQ_ERR_INVALID_ARGUMENT;
    *out = NULL;
    pseq_exr_writer_t *w = calloc(1, sizeof *w);
    if (!w)
        return PSEQ_ERR_OUT_OF_MEMORY;
    *out = w;
    w->fd = -1;
    pseq_exr_options_t defaults = PSEQ_EXR_OPTIONS;
    w->opt = options ? *options : defaults;
    if (!path || !*path)
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "no output path");
    w->path = dup_string(path);
    if (!w->path)
        return fail(w, PSEQ_ERR_OUT_OF_MEMORY, "out of memory");
    char said_path[PSEQ_MESSAGE_SIZE];
    if (pseq_output_begin(&w->out, path, (w->opt.flags & PSEQ_EXR_OVERWRITE) != 0, 0, said_path))
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "path too long");
    if (w->opt.size != sizeof(pseq_exr_options_t))
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "EXR options: size field %zu, expected %zu", w->opt.size,
                    sizeof(pseq_exr_options_t));
    if (w->opt.pixel_type != PSEQ_PIXEL_HALF && w->opt.pixel_type != PSEQ_PIXEL_FLOAT)
        return fail(w, PSEQ_ERR_UNSUPPORTED, "EXR channels are half or float, not pixel type %u", w->opt.pixel_type);
    if (!pseq_exr_compression_name(w->opt.compression))
        return fail(w, PSEQ_ERR_UNSUPPORTED, "unknown EXR compression %d", w->opt.compression);
    if (w->opt.zip_level < 0 || w->opt.zip_level > 9)
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "zip level %d outside 1..9", w->opt.zip_level);
    if (count == 0 || !parts)
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "no parts to write");
    if (count > 1 && !names)
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "a multi-part file needs part names");
    w->parts = calloc(count, sizeof *w->parts);
    if (!w->parts)
        return fail(w, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for %zu parts", count);
    w->count = count;
    for (size_t i = 0; i < count; i++) {
        const pseq_probe_t *p = &parts[i];
        if (p->width == 0 || p->height == 0 || p->width > INT32_MAX || p->height > INT32_MAX ||
            (p->channels != 1 && p->channels != 3 && p->channels != 4))
            return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "part %zu: %ux%u with %u channels cannot be written", i,
                        p->width, p->height, p->channels);
        w->parts[i] = *p;
        w->parts[i].pixels = NULL;
    }
    struct stat st;
    if (!(w->opt.flags & PSEQ_EXR_OVERWRITE) && stat(path, &st) == 0)
        return fail(w, PSEQ_ERR_EXISTS, "exists (not overwriting it)");

    w->fd = open(w->out.tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (w->fd < 0)
        return fail(w, PSEQ_ERR_IO, "cannot create %s: %s", w->out.tmp, strerror(errno));
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = on_exr_error;
    init.user_data = w;
    init.write_fn = write_stream;
    if (w->opt.zip_level)
        init.zip_level = w->opt.zip_level;
    char said[PSEQ_MESSAGE_SIZE] = "";
    exr_message_target = said;
    exr_result_t rv = exr_start_write(&w->ctx, w->out.tmp, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv) {
        exr_message_target = NULL;
        w->ctx = NULL;
        close_file(w);
        pseq_output_abort(&w->out);
        return fail_exr(w, rv, "starting the file", said);
    }
    exr_pixel_type_t type = w->opt.pixel_type == PSEQ_PIXEL_HALF ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT;
    for (size_t i = 0; i < count && !rv; i++) {
        const pseq_probe_t *p = &w->parts[i];
        int part = -1;
        rv = exr_add_part(w->ctx, names ? names[i] : NULL, EXR_STORAGE_SCANLINE, &part);
        if (!rv)
            rv = exr_initialize_required_attr_simple(w->ctx, part, (int32_t)p->width, (int32_t)p->height,
                                                     (exr_compression_t)w->opt.compression);
        for (uint32_t c = 0; c < p->channels && !rv; c++)
            rv = exr_add_channel(w->ctx, part, channel_name(p->channels, c), type,
                                 c == 3 ? EXR_PERCEPTUALLY_LINEAR : EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
        if (!rv && w->opt.zip_level)
            rv = exr_set_zip_compression_level(w->ctx, part, w->opt.zip_level);
        if (!rv)
            rv = set_probe_attributes(w->ctx, part, p, w->opt.comments);
    }
    if (!rv)
        rv = exr_write_header(w->ctx);
    exr_message_target = NULL;
    if (rv)
        return fail_exr(w, rv, "header", said);
    return PSEQ_OK;
}

/* ---- pixels: chunks compressed in parallel, written in order ----
 *
 * One parallel-for over the part's chunks, handed out in increasing y
 * (pseq_parallel_for_dynamic). Each thread keeps one encoding pipeline for
 * all its chunks; the pipeline's write step waits for its chunk's turn, so
 * the file is what a single thread would write. No deadlock: the chunk
 * whose turn it is was handed out before any chunk waiting for it, to a
 * thread that is encoding it. */

struct worker {
    struct part_job *job;
    int chunk;              /* the chunk being encoded */
    int started;            /* enc is initialised */
    exr_encode_pipeline_t enc;
    char message[PSEQ_MESSAGE_SIZE];
};

struct part_job {
    pseq_exr_writer_t *w;
    int part;
    const uint8_t *pixels;
    uint32_t width, channels, bytes_per_value;
    uint16_t user_type;
    int lines_per_chunk, chunks;
    pthread_mutex_t lock;
    pthread_cond_t turn_changed;
    int turn;               /* the chunk whose turn it is to be written */
    int failed;
    exr_result_t error;
    char message[PSEQ_MESSAGE_SIZE];
    struct worker workers[PSEQ_MAX_THREADS]; /* one per thread of the loop */
};

/* The encoder's write step: wait for this chunk's turn so that chunks
 * appear in increasing y (the part's line order), then write it. */
static exr_result_t write_in_order(exr_encode_pipeline_t *enc)
{
    struct worker *wk = enc->encoding_user_data;
    struct part_job *job = wk->job;
    pthread_mutex_lock(&job->lock);
    while (job->turn != wk->chunk && !job->failed)
        pthread_cond_wait(&job->turn_changed, &job->lock);
    exr_result_t rv = EXR_ERR_INCORRECT_CHUNK;
    if (!job->failed) {
        rv = exr_write_scanline_chunk((exr_context_t)enc->context, enc->part_index, enc->chunk.start_y,
                                      enc->compressed_buffer, enc->compressed_bytes);
        job->turn++;
    }
    pthread_cond_broadcast(&job->turn_changed);
    pthread_mutex_unlock(&job->lock);
    return rv;
}

static void point_channels(const struct part_job *job, exr_encode_pipeline_t *enc)
{
    size_t row = (size_t)job->width * job->channels * job->bytes_per_value;
    for (int c = 0; c < enc->channel_count; c++) {
        exr_coding_channel_info_t *ch = &enc->channels[c];
        int k = channel_index(job->channels, ch->channel_name);
        ch->user_bytes_per_element = (int16_t)job->bytes_per_value;
        ch->user_data_type = job->user_type;
        ch->user_pixel_stride = (int32_t)(job->channels * job->bytes_per_value);
        ch->user_line_stride = (int32_t)row;
        ch->encode_from_ptr =
            job->pixels + (size_t)enc->chunk.start_y * row + (size_t)(k < 0 ? 0 : k) * job->bytes_per_value;
    }
}

static void job_fail(struct part_job *job, exr_result_t rv, const char *message)
{
    pthread_mutex_lock(&job->lock);
    if (!job->failed) {
        job->failed = 1;
        job->error = rv;
        snprintf(job->message, sizeof job->message, "%s", message);
    }
    pthread_cond_broadcast(&job->turn_changed);
    pthread_mutex_unlock(&job->lock);
}

static int job_failed(struct part_job *job)
{
    pthread_mutex_lock(&job->lock);
    int failed = job->failed;
    pthread_mutex_unlock(&job->lock);
    return failed;
}

static void encode_chunks(void *arg, size_t begin, size_t end, int thread)
{
    struct part_job *job = arg;
    struct worker *wk = &job->workers[thread];
    exr_context_t ctx = job->w->ctx;
    exr_encode_pipeline_t *enc = &wk->enc;
    exr_message_target = wk->message;
    /* After a failure the chunks still to come are let go. */
    for (size_t k = begin; k < end && !job_failed(job); k++) {
        wk->chunk = (int)k;
        exr_chunk_info_t ci;
        exr_result_t rv = exr_write_scanline_chunk_info(ctx, job->part, wk->chunk * job->lines_per_chunk, &ci);
        if (!rv)
            rv = wk->started ? exr_encoding_update(ctx, job->part, &ci, enc)
                             : exr_encoding_initialize(ctx, job->part, &ci, enc);
        if (!rv) {
            point_channels(job, enc);
            if (!wk->started)
                rv = exr_encoding_choose_default_routines(ctx, job->part, enc);
            wk->started = 1;
        }
        if (!rv) {
            enc->yield_until_ready_fn = NULL;
            enc->write_fn = write_in_order;
            enc->encoding_user_data = wk;
            rv = exr_encoding_run(ctx, job->part, enc);
        }
        if (rv)
            job_fail(job, rv, wk->message);
    }
    exr_message_target = NULL;
}

static int thread_count(const pseq_exr_writer_t *w)
{
    /* Uncompressed chunks are single scanlines: copying, not worth a thread. */
    return w->opt.compression == PSEQ_EXR_NONE ? 1 : pseq_thread_count(w->opt.threads);
}

pseq_result_t pseq_exr_write_part(pseq_exr_writer_t *w, size_t part, const void *pixels, uint32_t pixel_type)
{
    if (!w)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (w->failed || w->finished || !w->ctx)
        return fail(w, PSEQ_ERR_STATE, "the EXR writer is %s", w->finished ? "finished" : "unusable after an error");
    if (part != w->next_part)
        return fail(w, PSEQ_ERR_STATE, "part %zu written out of order (expected %zu)", part, w->next_part);
    if (!pixels || (pixel_type != PSEQ_PIXEL_HALF && pixel_type != PSEQ_PIXEL_FLOAT))
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "part %zu: pixels must be half or float", part);
    const pseq_probe_t *p = &w->parts[part];
    struct part_job job = {
        .w = w, .part = (int)part, .pixels = pixels, .width = p->width, .channels = p->channels,
        .bytes_per_value = pixel_type == PSEQ_PIXEL_HALF ? 2 : 4,
        .user_type = pixel_type == PSEQ_PIXEL_HALF ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT,
    };
    exr_result_t rv = exr_get_scanlines_per_chunk(w->ctx, (int)part, &job.lines_per_chunk);
    if (rv)
        return fail_exr(w, rv, "scanlines per chunk", NULL);
    job.chunks = (int)((p->height + (uint32_t)job.lines_per_chunk - 1) / (uint32_t)job.lines_per_chunk);
    for (int t = 0; t < PSEQ_MAX_THREADS; t++) {
        job.workers[t].job = &job;
        job.workers[t].enc = (exr_encode_pipeline_t)EXR_ENCODE_PIPELINE_INITIALIZER;
    }
    pthread_mutex_init(&job.lock, NULL);
    pthread_cond_init(&job.turn_changed, NULL);
    pseq_parallel_for_dynamic(thread_count(w), (size_t)job.chunks, 1, encode_chunks, &job);
    for (int t = 0; t < PSEQ_MAX_THREADS; t++)
        if (job.workers[t].started)
            exr_encoding_destroy(w->ctx, &job.workers[t].enc);
    pthread_mutex_destroy(&job.lock);
    pthread_cond_destroy(&job.turn_changed);
    if (job.failed)
        return fail_exr(w, job.error, "writing pixels", job.message);
    w->next_part++;
    return PSEQ_OK;
}

/* ---- finish and close ---- */

pseq_result_t pseq_exr_finish(pseq_exr_writer_t *w)
{
    if (!w)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (w->failed || w->finished || !w->ctx)
        return fail(w, PSEQ_ERR_STATE, "the EXR writer is %s", w->finished ? "finished" : "unusable after an error");
    if (w->next_part != w->count)
        return fail(w, PSEQ_ERR_STATE, "%zu of %zu parts written", w->next_part, w->count);
    char said[PSEQ_MESSAGE_SIZE] = "";
    exr_message_target = said;
    exr_result_t rv = exr_finish(&w->ctx);
    exr_message_target = NULL;
    w->ctx = NULL;
    w->finished = 1;
    if (rv) {
        close_file(w);
        pseq_output_abort(&w->out);
        return fail_exr(w, rv, "finishing the file", said);
    }
    int closed = close_file(w) == 0;
    int e = errno;
    pseq_result_t rc = pseq_output_commit(&w->out, closed, said);
    if (!closed)
        return fail(w, PSEQ_ERR_IO, "%s", strerror(e));
    if (rc) {
        snprintf(w->message, sizeof w->message, "%s", said);
        w->failed = 1;
    }
    return rc;
}

void pseq_exr_close(pseq_exr_writer_t **pw)
{
    if (!pw || !*pw)
        return;
    pseq_exr_writer_t *w = *pw;
    *pw = NULL;
    if (w->ctx) { /* unfinished: let OpenEXR free what it holds, then drop the file */
        char ignored[PSEQ_MESSAGE_SIZE] = "";
        exr_message_target = ignored;
        exr_finish(&w->ctx);
        exr_message_target = NULL;
    }
    if (w->fd >= 0) {
        close_file(w);
        pseq_output_abort(&w->out);
    }
    free(w->parts);
    free(w->path);
    free(w);
}

const char *pseq_exr_message(const pseq_exr_writer_t *w)
{
    return w ? w->message : "";
}
