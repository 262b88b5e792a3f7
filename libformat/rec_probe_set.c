/* rec_probe_set.c — probe-set records (spec/format.md §6.12): a volume's
 * bytes under kind 13, whose probes lie anywhere and whose z (the
 * coordinate along the set's principal axis) need only be non-decreasing.
 * The codec is the volume's (rec_probe.c), so the two cannot drift apart. */
#include "internal.h"

pseq_result_t pseq_write_probe_set(pseq_writer_t *w, const pseq_probe_set_t *s)
{
    return volume_kind_write(w, s, PSEQ_CODEC_NONE, PSEQ_KIND_PROBE_SET);
}

pseq_result_t pseq_write_probe_set_reserve(pseq_writer_t *w, const pseq_probe_set_t *s)
{
    return volume_kind_start(w, s, PSEQ_CODEC_NONE, 1, PSEQ_KIND_PROBE_SET);
}

pseq_result_t pseq_parse_probe_set(const pseq_payload_t *p, pseq_probe_set_t *s)
{
    return volume_kind_parse(p, s, 0);
}
