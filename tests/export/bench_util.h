/* bench_util.h — what the export and conversion benchmarks share: a clock,
 * medians, running a command and its peak memory, and a scratch folder. */
#ifndef PSEQ_EXPORT_BENCH_UTIL_H
#define PSEQ_EXPORT_BENCH_UTIL_H

#include <stdint.h>

double bench_now(void);
double bench_median(double *values, int n);
/* Run `command` through /bin/sh; returns its exit status, and its peak
 * resident memory (KiB, from wait4) in *max_rss_kib when not NULL. */
int bench_run(const char *command, long *max_rss_kib);
/* Seconds a plain copy of `from` to `to` takes (read/write, 1 MiB pieces). */
double bench_copy(const char *from, const char *to);

#endif /* PSEQ_EXPORT_BENCH_UTIL_H */
