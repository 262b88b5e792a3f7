#!/bin/sh
# info-damaged-kv.sh — `pseq info` on a file whose session or provenance
# record is damaged (issue 12): it used to leave the record out in silence
# and exit 0. Like every other damaged record it must be named on stderr
# and in the JSON "damaged" array, the rest still reported, exit 1.
. "$top_srcdir/tests/cli/lib.sh"
# Damage one byte of the payload of the first record of KIND (spec/format.md
# §3: records follow the 64-byte file header, each a 64-byte header with kind
# at byte 4 and stored_size at byte 32, then the payload padded to 64 bytes),
# found by walking the file here rather than with pseq.
damage() { # $1 file, $2 kind number; prints the record's offset
  "${PYTHON3_SYSTEM:-python3}" - "$1" "$2" <<'PY'
import struct, sys
path, kind = sys.argv[1], int(sys.argv[2])
data = bytearray(open(path, "rb").read())
at = 64
while at + 64 <= len(data) and data[at:at + 4] == b"PREC":
    k, = struct.unpack_from("<H", data, at + 4)
    size, = struct.unpack_from("<Q", data, at + 32)
    if k == kind and size > 0:
        data[at + 64] ^= 0xFF
        open(path, "wb").write(data)
        print(at)
        sys.exit(0)
    at += 64 + (size + 63) // 64 * 64
sys.exit("no record of kind %d in %s" % (kind, path))
PY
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
