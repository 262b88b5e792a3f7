#!/bin/sh
# CLI tests of pseq convert (issue 3): what the command prints, that the
# result verifies and says what was done, and every refusal in one line.
. "$top_srcdir/tests/cli/lib.sh"
fixture="$top_builddir/tests/export/make-fixture"
py="${PYTHON3_SYSTEM:-python3}"
"$fixture" f.pseq --probes 6 --volume --truth || exit 99
before=$(cksum < f.pseq)

expect 0 "$PSEQ" convert f.pseq small.pseq --size 32x16 --probe-pixel rgb9e5 --spacing 0.005 --frames 101:104 --codec zstd --level 9
grep_out "small.pseq: [0-9]* records"
expect 0 "$PSEQ" verify small.pseq
expect 0 "$PSEQ" info --json small.pseq
$py - <<'PY' || fail "info of the converted file"
import json
j = json.load(open("out"))
assert j["volumes"][0]["width"] == 32 and j["volumes"][0]["probes"] == 7, j["volumes"]
assert "latlong 32x16 rgb9e5" in j["probes"] and "latlong 32x16 float ground-truth" in j["probes"], j["probes"]
assert j["kinds"]["calibration"]["count"] == 1 and j["kinds"]["tracking"]["count"] == 1
p = j["provenance"][-1]
assert p["tool"] == "pseq convert" and "probeseq" in p["version"], p
assert p["command"].startswith("pseq convert f.pseq small.pseq --size 32x16"), p
assert "size=32x16" in p["options"] and "spacing=0.005" in p["options"] and "frames=101:104" in p["options"], p
assert j["provenance"][0]["tool"] == "tests/export/fixture"
PY
[ "$(cksum < f.pseq)" = "$before" ] || fail "the input changed"

# mapped access: every record uncompressed
expect 0 "$PSEQ" convert f.pseq flat.pseq --codec none -q
[ -s out ] && fail "-q printed"
expect 0 "$PSEQ" info --json flat.pseq
$py -c 'import json; j=json.load(open("out")); assert j["volumes"][0]["mapped"] and j["compression_ratio"] == 1.0, j' \
  || fail "--codec none left compressed records"

# the transform codec: a volume-coded record, smaller, decoded back for use
expect 0 "$PSEQ" convert f.pseq coded.pseq --volume-codec wavelet --codec-error 0.002 --codec-block 4
grep_out "volume: 6 slices -> 6, [0-9]* bytes stored, relative error"
expect 0 "$PSEQ" verify coded.pseq
expect 0 "$PSEQ" info coded.pseq; grep_out "volume-coded  *1"
expect 1 "$PSEQ" export vdb coded.pseq -o x.vdb; expect_stderr_line "pseq export vdb: coded.pseq: holds a coded volume only; decode it first (pseq convert --volume-codec none)"
expect 0 "$PSEQ" convert coded.pseq plain.pseq --volume-codec none -q
expect 0 "$PSEQ" export vdb plain.pseq -o plain.vdb
expect 2 "$PSEQ" convert f.pseq x.pseq --codec-error 0.01 --volume-codec none; grep_err "go with --volume-codec wavelet"
expect 2 "$PSEQ" convert f.pseq x.pseq --adaptive 0.01 --spacing 0.01; grep_err "not both"
expect 0 "$PSEQ" convert f.pseq fewer.pseq --adaptive 0.001; grep_out "volume: 6 slices -> 2"

# bad input: one line each, nothing written, input untouched
expect 2 "$PSEQ" convert f.pseq x.pseq --mapping cubemap; grep_err "unknown mapping 'cubemap'"
expect 2 "$PSEQ" convert f.pseq x.pseq --frames 9:3; expect_stderr_line "pseq convert: --frames: the range 9:3 is empty"
expect 1 "$PSEQ" convert f.pseq x.pseq --z 5:6; expect_stderr_line "pseq convert: f.pseq: the chosen frames and positions keep none of its 12 probes"
expect 2 "$PSEQ" convert f.pseq x.pseq --volume-pixel rgbe; grep_err "volume slices are half or float"
expect 2 "$PSEQ" convert f.pseq x.pseq --probe-pixel jpeg; grep_err "unknown pixel type 'jpeg'"
expect 2 "$PSEQ" convert f.pseq x.pseq --level 5 --codec none; grep_err "--level goes with --codec zstd"
expect 2 "$PSEQ" convert f.pseq f.pseq; grep_err "is the input"
expect 1 "$PSEQ" convert f.pseq small.pseq; expect_stderr_line "pseq convert: small.pseq exists (not overwriting it)"
expect 0 "$PSEQ" convert f.pseq small.pseq -f -q
expect 1 "$PSEQ" convert f.pseq /nonexistent-dir/x.pseq; grep_err "/nonexistent-dir/x.pseq"
[ "$(wc -l < err)" -eq 1 ] || fail "unwritable output: more than one line"
"$fixture" novol.pseq --probes 2 || exit 99
expect 1 "$PSEQ" convert novol.pseq x.pseq --spacing 0.01; expect_stderr_line "pseq convert: novol.pseq: holds no probe volume (--spacing works on volumes)"
expect 1 "$PSEQ" convert novol.pseq x.pseq --volume-codec wavelet; expect_stderr_line "pseq convert: novol.pseq: holds no probe volume (--volume-codec works on volumes)"
expect 1 "$PSEQ" convert missing.pseq x.pseq; expect_stderr_line "pseq convert: missing.pseq: No such file or directory"
expect 2 "$PSEQ" convert f.pseq; grep_err "convert needs IN and OUT"
expect 0 "$PSEQ" convert --help; grep_out "usage: pseq convert"
ls x.* 2>/dev/null && fail "an output appeared after a failure"
[ "$(cksum < f.pseq)" = "$before" ] || fail "the input changed"
finish
