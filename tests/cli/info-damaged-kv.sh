#!/bin/sh
# info-damaged-kv.sh — `pseq info` on a file whose session or provenance
# record is damaged (issue 12): it used to leave the record out in silence
# and exit 0. Like every other damaged record it must be named on stderr
# and in the JSON "damaged" array, the rest still reported, exit 1.
. "$top_srcdir/tests/cli/lib.sh"
# Damage one byte of the payload of the first record of KIND; prints the
# record's offset (record_offset, lib.sh).
damage() { # $1 file, $2 kind number
  at=$(record_offset "$1" "$2") || return 1
  printf '\377' | dd of="$1" bs=1 seek=$((at + 64)) conv=notrunc 2> /dev/null
  echo "$at"
}
for record in session:1 provenance:9; do
  name=${record%:*}
  cp "$files/good-every-kind.pseq" "$name.pseq"
  offset=$(damage "$name.pseq" "${record#*:}") || { fail "could not damage the $name record"; continue; }
  expect 1 "$PSEQ" info "$name.pseq"
  grep_out "volume: 3 probes"
  grep_err "^pseq info: $name.pseq: damaged: $name record [0-9]* at offset $offset: payload checksum"
  [ "$(wc -l < err)" -eq 1 ] || fail "$name: not one line for one damaged record: $(cat err)"
  expect 1 "$PSEQ" info --json "$name.pseq"
  "${PYTHON3_SYSTEM:-python3}" -c '
import json, sys
name, offset = sys.argv[1], int(sys.argv[2])
j = json.load(open("out"))
d = j["damaged"]
assert len(d) == 1 and d[0]["kind"] == name and d[0]["offset"] == offset, d
assert j[name] == [], j[name]
other = "provenance" if name == "session" else "session"
assert len(j[other]) == 1, j[other]' "$name" "$offset" || fail "info --json does not list the damaged $name record alone"
done
finish
