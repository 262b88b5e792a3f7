/* error.c — result code texts, names of kinds, the version string and the
 * one message formatter behind every per-handle message. */
#include <stdio.h>

#include "config.h"
#include "internal.h"

const char *pseq_strerror(pseq_result_t code)
{
    switch (code) {
    case PSEQ_OK: return "success";
    case PSEQ_ERR_INVALID_ARGUMENT: return "invalid argument";
    case PSEQ_ERR_OUT_OF_MEMORY: return "out of memory";
    case PSEQ_ERR_IO: return "input/output error";
    case PSEQ_ERR_BAD_MAGIC: return "not a probeseq container (bad magic)";
    case PSEQ_ERR_VERSION: return "unsupported format version";
    case PSEQ_ERR_TRUNCATED: return "file is truncated";
    case PSEQ_ERR_CHECKSUM: return "checksum mismatch";
    case PSEQ_ERR_CORRUPT: return "corrupt structure";
    case PSEQ_ERR_DECOMPRESS: return "decompression failed";
    case PSEQ_ERR_LIMIT: return "size or count exceeds the reader's limits";
    case PSEQ_ERR_NO_INDEX: return "no index (unfinished or truncated file; try pseq recover)";
    case PSEQ_ERR_NOT_FOUND: return "no such record";
    case PSEQ_ERR_UNSUPPORTED: return "unsupported codec, mapping or pixel type";
    case PSEQ_ERR_EXISTS: return "output already exists";
    case PSEQ_ERR_COMPRESS: return "compression failed";
    case PSEQ_ERR_BUFFER_TOO_SMALL: return "buffer too small";
    case PSEQ_ERR_WRONG_KIND: return "wrong record kind";
    case PSEQ_ERR_STATE: return "call out of order";
    }
    return "unknown error code";
}

const char *pseq_version_string(void)
{
    return "probeseq " PACKAGE_VERSION ", format 1.0";
}

const char *pseq_kind_name(uint16_t kind)
{
    switch (kind) {
    case PSEQ_KIND_SESSION: return "session";
    case PSEQ_KIND_CAMERA: return "camera";
    case PSEQ_KIND_CALIBRATION: return "calibration";
    case PSEQ_KIND_RAW_FRAME: return "raw-frame";
    case PSEQ_KIND_EXPOSURE_STACK: return "exposure-stack";
    case PSEQ_KIND_TRACKING: return "tracking";
    case PSEQ_KIND_PROBE: return "probe";
    case PSEQ_KIND_VOLUME: return "volume";
    case PSEQ_KIND_PROVENANCE: return "provenance";
    case PSEQ_KIND_GAP: return "gap";
    case PSEQ_KIND_VOLUME_CODED: return "volume-coded";
    case PSEQ_KIND_LIGHT_TABLES: return "light-tables";
    case PSEQ_KIND_PROBE_SET: return "probe-set";
    case PSEQ_KIND_TRACKING_UNCERTAINTY: return "tracking-uncertainty";
    case PSEQ_KIND_INDEX: return "index";
    }
    return NULL;
}

pseq_result_t report(char *buf, pseq_result_t code, const char *fmt, ...)
{
    if (buf) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(buf, PSEQ_MESSAGE_SIZE, fmt, ap);
        va_end(ap);
    }
    return code;
}
