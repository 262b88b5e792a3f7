/* fixtures.h — what the libformat tests share: a temporary folder, a sample
 * container with one record of every kind, and file helpers. */
#ifndef PSEQ_TEST_FIXTURES_H
#define PSEQ_TEST_FIXTURES_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "pseq_records.h"

/* A fresh folder under $TMPDIR (removed by fixture_cleanup), and a path in it. */
const char *fixture_dir(void);
const char *fixture_path(const char *name);
void fixture_cleanup(void);

/* Write a container at `path` holding one record of every kind (with both
 * codecs among them); returns the number of records written. */
size_t fixture_write_sample(const char *path, int codec, const pseq_init_t *init);

/* Deterministic test data. */
void fixture_fill(uint8_t *p, size_t n, uint32_t seed);

/* Whole-file helpers; fixture_read returns malloc'd bytes. */
uint8_t *fixture_read(const char *path, size_t *size);
void fixture_write(const char *path, const uint8_t *data, size_t size);

#define FIX_W 37 /* odd width: exercises the 4-bit exponent's last nibble */
#define FIX_H 23
#define FIX_N 8

#endif
