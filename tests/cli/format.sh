#!/bin/sh
# CLI tests of pseq info, verify and recover (issue 2).
. "$top_srcdir/tests/cli/lib.sh"

# front end
expect 0 "$PSEQ" --version; grep_out "probeseq .*format 1.0"
expect 0 "$PSEQ" help; grep_out "verify"
expect 0 "$PSEQ" help info; grep_out "usage: pseq info"
expect 0 "$PSEQ" info --help; grep_out "usage: pseq info"
expect 2 "$PSEQ"
expect 2 "$PSEQ" no-such-command; grep_err "not a command"

# info
cp "$files/good-every-kind.pseq" every.pseq
expect 0 "$PSEQ" info every.pseq; expect_stdout info-every-kind.txt
expect 0 "$PSEQ" info --json every.pseq
"${PYTHON3_SYSTEM:-python3}" -c 'import json,sys; j=json.load(open("out")); assert j["records"]==23 and j["kinds"]["raw-frame"]["count"]==12, j' \
  || fail "info --json is not the expected JSON"
expect 2 "$PSEQ" info; grep_err "pseq info: no FILE given"
expect 2 "$PSEQ" info --bogus every.pseq; grep_err "unknown option '--bogus'"
expect 1 "$PSEQ" info missing.pseq; expect_stderr_line "pseq info: missing.pseq: No such file or directory"
expect 1 "$PSEQ" info "$files/bad-truncated.pseq"; grep_err "bad-truncated.pseq: .*(unfinished or truncated?)"
[ "$(wc -l < err)" -eq 1 ] || fail "info on a truncated file: more than one line"

# verify: clean files, and each bad file named with offset and kind
for f in "$files"/good-*.pseq; do
  expect 0 "$PSEQ" verify "$f"; grep_out ": ok,"
done
for f in "$files"/bad-*.pseq; do
  expect 1 "$PSEQ" verify "$f"
  grep_out "offset [0-9]"
done
expect 1 "$PSEQ" verify "$files/bad-payload-checksum.pseq"; grep_out "offset [0-9]* raw-frame: raw-frame record: payload checksum"
expect 1 "$PSEQ" verify -q "$files/bad-payload-checksum.pseq"; [ -s out ] && fail "verify -q printed"
expect 2 "$PSEQ" verify
# a damaged file header is named once (issue 12: "file header: file header:")
cp "$files/good-minimal.pseq" header.pseq
printf 'X' | dd of=header.pseq bs=1 seek=20 conv=notrunc 2>/dev/null
expect 1 "$PSEQ" verify header.pseq; grep_out "offset 0 -: file header: checksum"
grep -q "file header: file header" out && fail "verify names the file header twice: $(cat out)"

# recover: IN untouched, OUT valid, only when complete
cp "$files/bad-truncated.pseq" cut.pseq
before=$(cksum < cut.pseq)
expect 0 "$PSEQ" recover cut.pseq fixed.pseq; grep_out "kept [0-9]* records"
[ "$(cksum < cut.pseq)" = "$before" ] || fail "recover modified its input"
expect 0 "$PSEQ" verify fixed.pseq
expect 1 "$PSEQ" recover cut.pseq fixed.pseq; grep_err "exists"
expect 0 "$PSEQ" recover --force cut.pseq fixed.pseq
expect 2 "$PSEQ" recover cut.pseq cut.pseq; grep_err "is the input"
expect 1 "$PSEQ" recover "$files/bad-magic.pseq" nothing.pseq
[ -e nothing.pseq ] && fail "recover left an output for a non-container"
[ -e nothing.pseq.partial ] && fail "recover left a partial output"
expect 0 "$PSEQ" recover "$files/bad-record-header-checksum.pseq" resynced.pseq; grep_err "dropped"
expect 0 "$PSEQ" verify resynced.pseq
finish
