#!/bin/sh
# info-damaged.sh — `pseq info` on a file whose volume record is damaged
# (issue 12, item 6): it used to leave the volume line out and exit 0. It
# must still report what it can read, say which record is damaged, and
# exit 1, as verify does.
. "$top_srcdir/tests/cli/lib.sh"
"$top_builddir/tests/export/make-fixture" v.pseq --probes 6 --size 32x16 --volume || exit 99
size=$(wc -c < v.pseq)
# The volume (37 KB of float slices) lies before the provenance, the index
# and the footer (under 2 KB): 20000 bytes from the end is inside its payload.
printf 'XXXXXXXX' | dd of=v.pseq bs=1 seek=$((size - 20000)) conv=notrunc 2> /dev/null
expect 1 "$PSEQ" verify v.pseq; grep_out "volume: volume record: payload checksum"
expect 1 "$PSEQ" info v.pseq
grep_out "probes: 6 latlong 32x16"
grep_err "^pseq info: v.pseq: damaged: volume record [0-9]* at offset [0-9]*: payload checksum"
[ "$(wc -l < err)" -eq 1 ] || fail "more than one line for one damaged record: $(cat err)"
expect 1 "$PSEQ" info --json v.pseq
"${PYTHON3_SYSTEM:-python3}" -c 'import json; j=json.load(open("out")); d=j["damaged"]; assert len(d)==1 and d[0]["kind"]=="volume" and j["volumes"]==[], j' \
  || fail "info --json does not list the damaged volume"
finish
