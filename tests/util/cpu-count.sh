#!/bin/sh
# cpu-count.sh — the one processor count (libformat/util/parallel.h) is the
# CPUs this process may run on, as nproc(1) (coreutils) counts them, so a
# Slurm task or `taskset` limited to N cores uses N threads, not every core.
. "$top_srcdir/tests/cli/lib.sh"
count="$top_builddir/tests/util/test-parallel"
nproc_of() { env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT "$@" nproc; }
capped() { [ "$1" -gt 64 ] && echo 64 || echo "$1"; }

run "$count" --cpu-count
[ "$status" -eq 0 ] || fail "test-parallel --cpu-count exited $status"
[ "$(cat out)" = "$(capped "$(nproc_of)")" ] || fail "unrestricted: $(cat out), nproc says $(nproc_of)"

if command -v taskset >/dev/null && taskset -c 0 true 2>/dev/null; then
  run taskset -c 0 "$count" --cpu-count
  [ "$(cat out)" = 1 ] || fail "taskset -c 0: $(cat out) CPUs, expected 1"
  # The first two CPUs this process may use, where it may use two.
  two=$(/usr/bin/python3 -c "import os; c = sorted(os.sched_getaffinity(0)); print('%d,%d' % (c[0], c[1]) if len(c) > 1 else '')")
  if [ -n "$two" ]; then
    run taskset -c "$two" "$count" --cpu-count
    [ "$(cat out)" = 2 ] || fail "taskset -c $two: $(cat out) CPUs, expected 2"
    [ "$(cat out)" = "$(nproc_of taskset -c "$two")" ] || fail "taskset -c $two: nproc disagrees"
  fi
else
  echo "taskset unusable here: the restricted case is not tested"
fi
finish
