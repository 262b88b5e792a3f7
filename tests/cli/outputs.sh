#!/bin/sh
# outputs.sh — outputs are checked before the work, and damage is said
# against the file it is in (issue 12, the smaller items):
# - every command that writes refuses an output in a missing folder, under
#   a file, or naming a folder, with one line naming it and nothing written
#   (render rendered first; assemble --png wrote the container, then failed);
#   given a damaged input too, it names the output: the check came first;
# - a damaged record of an input is reported against the input's name
#   (convert and calibrate named the output, export named no file at all).
. "$top_srcdir/tests/cli/lib.sh"
. "$top_srcdir/tests/cli/inputs.sh"
# damaged inputs: 8 bytes inside a payload (verify says which record)
damage() { cp "$1" "$2"; printf 'XXXXXXXX' | dd of="$2" bs=1 seek="$3" conv=notrunc 2> /dev/null; }
damage vol.pseq dvol.pseq $(($(wc -c < vol.pseq) - 20000))
expect 1 "$PSEQ" verify dvol.pseq; grep_out "offset [0-9]* volume: volume record: payload checksum"
mkdir folder
touch plain
before=$(ls | sort)

# writes_to OUT CMD...: CMD with OUT in each unwritable place (OUT's
# occurrences in CMD replaced), then nothing new may appear
writes_to() {
  out=$1; shift
  for bad in missing/dir/$out plain/$out folder; do
    args=""
    for a in "$@"; do [ "$a" = "$out" ] && a=$bad; args="$args '$a'"; done
    eval "run $args"
    [ "$status" -eq 1 ] || fail "$* into $bad: exit $status: $(cat err)"
    [ "$(wc -l < err)" -eq 1 ] || fail "$* into $bad: stderr is not one line: $(cat err)"
    grep -q -- "$bad" err || fail "$* into $bad: the message does not name it: $(cat err)"
  done
  [ "$(ls | sort | grep -v '^out$\|^err$')" = "$(echo "$before" | grep -v '^out$\|^err$')" ] ||
    fail "$*: something was written: $(ls)"
}
writes_to o.pseq "$PSEQ" assemble -q sim.pseq o.pseq
writes_to o.pseq "$PSEQ" convert dvol.pseq o.pseq
writes_to o.exr "$PSEQ" export exr dvol.pseq --volume -o o.exr
writes_to o.vdb "$PSEQ" export vdb dvol.pseq -o o.vdb
writes_to o.exr "$PSEQ" render -q scene.json -o o.exr
writes_to o.pseq "$PSEQ" import o.pseq probe.exr --mapping latlong
writes_to o.pseq "$PSEQ" capture simulate -q --size 32 --frames 2 o.pseq
writes_to o.pseq "$PSEQ" capture record o.pseq --from stream.raw
writes_to o.pseq "$PSEQ" recover dvol.pseq o.pseq
writes_to o.pseq "$PSEQ" calibrate rotation dvol.pseq o.pseq
writes_to o.png "$PSEQ" fig9 -o o.png
writes_to o.png "$PSEQ" fig7 -o o.png
# assemble --png: the preview's folder is checked with OUT's, before the work
writes_to o.png "$PSEQ" assemble -q --png o.png sim.pseq asm.pseq
[ -e asm.pseq ] && fail "assemble --png into a missing folder wrote the container"
# an existing output without --force: refused before the work
cp vol.pseq taken.pseq
expect 1 "$PSEQ" convert dvol.pseq taken.pseq; expect_stderr_line "pseq convert: taken.pseq exists (not overwriting it)"
cmp -s vol.pseq taken.pseq || fail "convert changed an existing output"

# damage named against the input
# the tracking record (kind 6): its offset depends on the session's text,
# which names the data folder, so it is found rather than assumed
tracking_at=$(record_offset sim.pseq 6) || exit 99
damage sim.pseq dsim.pseq $((tracking_at + 64 + 8))
expect 1 "$PSEQ" verify dsim.pseq; grep_out "offset [0-9]* tracking: tracking record: payload checksum"
expect 1 "$PSEQ" convert dsim.pseq o.pseq; grep_err "^pseq convert: dsim.pseq: tracking record"
expect 1 "$PSEQ" calibrate rotation dsim.pseq o.pseq; grep_err "^pseq calibrate rotation: dsim.pseq: tracking record"
[ "$(wc -l < err)" -eq 1 ] || fail "calibrate on a damaged input: more than one line: $(cat err)"
expect 1 "$PSEQ" convert dvol.pseq o.pseq; grep_err "^pseq convert: dvol.pseq: volume record"
expect 1 "$PSEQ" export vdb dvol.pseq -o o.vdb; grep_err "^pseq export vdb: dvol.pseq: volume record"
expect 1 "$PSEQ" export vdb dvol.pseq -o o.vdb --lighting; grep_err "^pseq export vdb: dvol.pseq: volume record"
grep -q "dvol.pseq: dvol.pseq" err && fail "export vdb --lighting names the input twice: $(cat err)"
expect 1 "$PSEQ" export exr dvol.pseq --volume -o 'o.%04d.exr'; grep_err "^pseq export exr: dvol.pseq: volume record"
ls o.* 2> /dev/null && fail "an output appeared after a failure"
finish
