#!/bin/sh
# kill.sh — kill -9 at random moments of pseq archive add (--copy and
# --move): the catalog stays consistent (check_catalog.py), each file is
# either fully catalogued or not at all, and a --move never loses its
# source before its entry is committed. The seed is printed; set
# PSEQ_TEST_SEED to replay a run.
. "$top_srcdir/tests/cli/lib.sh"
. "$top_srcdir/tests/archive/lib.sh"
seed=${PSEQ_TEST_SEED:-$(od -An -N2 -tu2 /dev/urandom | tr -d ' ')}
echo "kill.sh: seed $seed" >&2
n=8
i=0
while [ $i -lt $n ]; do
  "$top_builddir/tests/export/make-fixture" "k$i.pseq" --probes $((4 + i)) --size 256x128 || exit 99
  i=$((i + 1))
done
"$PSEQ" archive init A > /dev/null || exit 99
delays=$("$PY" -c 'import random, sys; r = random.Random(int(sys.argv[1])); print(" ".join("%.3f" % r.uniform(0, 0.25) for _ in range(int(sys.argv[2]))))' "$seed" $n)
i=0
for delay in $delays; do
  f="k$i.pseq" mode=--copy
  [ $((i % 2)) -eq 1 ] && mode=--move && cp "$f" "m$i.pseq" && f="m$i.pseq"
  want=$(sha "k$i.pseq")
  "$PSEQ" archive add A "$f" $mode > /dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  "$PY" "$check_catalog" --allow-orphans A || fail "after a kill at ${delay}s of add $mode $f"
  in=$("$PY" -c 'import sqlite3, sys; db = sqlite3.connect("file:A/catalog.sqlite?mode=ro", uri=True); print(db.execute("SELECT count(*) FROM files WHERE sha256 = ?", (sys.argv[1],)).fetchone()[0])' "$want")
  if [ "$mode" = --move ] && [ "$in" -eq 0 ]; then
    [ -f "$f" ] && [ "$(sha "$f")" = "$want" ] || fail "--move killed at ${delay}s lost its source before the commit"
  fi
  [ -f "$f" ] && [ "$(sha "$f")" != "$want" ] && fail "add changed its source"
  i=$((i + 1))
done
# Whatever was left half-done goes in now; the killed adds' temporaries go.
i=0
while [ $i -lt $n ]; do
  f="k$i.pseq"
  [ -f "m$i.pseq" ] && f="m$i.pseq"
  expect 0 "$PSEQ" archive add A "$f"
  i=$((i + 1))
done
digests=""
i=0
while [ $i -lt $n ]; do digests="$digests $(sha "k$i.pseq")"; i=$((i + 1)); done
# shellcheck disable=SC2086
"$PY" "$check_catalog" A $digests || fail "catalog check at the end"
[ -z "$(ls A/tmp)" ] || fail "temporary files of killed adds left: $(ls A/tmp)"
finish
