/* provenance.h — the provenance record (spec/format.md §6.1, revision 2) of
 * a capture tool that derives its output from one container: pseq calibrate
 * and pseq track copy their input and add what they estimated. */
#ifndef PSEQ_CAPTURE_PROVENANCE_H
#define PSEQ_CAPTURE_PROVENANCE_H

#include "pseq.h"

/* Append tool, version, command (tool when NULL), options, inputs (the path),
 * time and input_digests (XXH3-128 of every byte of input). */
pseq_result_t capture_write_provenance(pseq_writer_t *w, const char *tool, const char *command, const char *options,
                                       const char *input);

#endif
