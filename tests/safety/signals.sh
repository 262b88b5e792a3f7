#!/bin/sh
# signals.sh — SIGINT and SIGTERM at several moments of every long command
# (issue 12 item 3): exit status 128 + the signal, one line saying so, no
# temporary left (.partial, .tmp-PID, fig9's scratch folder), an existing
# output byte for byte as it was, and a re-run that succeeds. Then kill -9:
# a command that derives data removes the stale .partial under --force and
# says so; capture record ends cleanly on a signal (a finished file that
# verifies, every frame equal to what was sent) and, after kill -9, refuses
# to touch the .partial it left and names the pseq recover command, which
# then works. Moments are fractions of a timed full run, so that they fall
# early and late in the work whatever the machine's load.
set -u
: "${PSEQ:?}" "${top_builddir:?}" "${top_srcdir:?}"
py="${PYTHON3_SYSTEM:-python3}"
RAWTOOL="$top_builddir/tests/capture-io/rawtool"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/pseq-signals.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
export TMPDIR="$tmp" PSEQ_QUIET=1 # fig9's scratch folder lands where leftovers are looked for
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# A script's background jobs ignore SIGINT (and pseq keeps it ignored then):
# start them with SIGINT at its default, as from a terminal.
start() {
  "$py" -c 'import os, signal, sys
signal.signal(signal.SIGINT, signal.SIG_DFL)
os.execvp(sys.argv[1], sys.argv[1:])' "$@" > out 2> err &
  pid=$!
}
now_ms() { "$py" -c 'import time; print(int(time.monotonic() * 1000))'; }
leftovers() { find . \( -name '*.partial' -o -name '*.tmp-*' -o -name 'pseq-fig*' \) -print; }
sums() { for f in "$@"; do cksum < "$f"; done; }
# intact OUTPUTS...: each output has the checksum it had (before.sums), or
# is a complete new file (a signal that came after its rename), read to the
# end by a reader no one here wrote (OpenImageIO, OpenVDB) or pseq verify.
intact() {
  i=0
  for f in "$@"; do
    i=$((i + 1))
    [ "$(cksum < "$f")" = "$(sed -n "${i}p" before.sums)" ] && continue
    case $f in
      *.pseq) "$PSEQ" verify -q "$f" ;;
      *.vdb) "$py" -c 'import sys, pyopenvdb; assert pyopenvdb.readAll(sys.argv[1])[0]' "$f" ;;
      *) "$py" -c 'import sys, OpenImageIO as oiio; i = oiio.ImageInput.open(sys.argv[1]); assert i and i.read_image() is not None' "$f" ;;
    esac || return 1
  done
}
signum() { case $1 in INT) echo 2 ;; TERM) echo 15 ;; esac; }

# interrupted NAME "OUTPUTS" CMD...: full runs make the outputs and time it;
# then SIGINT at 15% of its time, SIGTERM at 60%, and each once a
# temporary file appears; then a re-run.
interrupted() {
  name=$1 outputs=$2; shift 2
  "$@" > out 2> err || { fail "$name: the first run failed: $(cat err)"; return; }
  # timed on a second, warm run: a cold first run can take several times as
  # long, and signals timed by it would then come after the end
  t0=$(now_ms)
  "$@" > out 2> err || { fail "$name: the second run failed: $(cat err)"; return; }
  ms=$(($(now_ms) - t0))
  sums $outputs > before.sums
  stopped=0
  for moment in INT:15 INT:temp TERM:60 TERM:temp; do
    sig=${moment%:*} pct=${moment#*:}
    start "$@"
    if [ $pct = temp ]; then # as soon as a temporary is seen (the writing itself)
      n=0
      while [ -z "$(leftovers)" ] && [ $n -lt 1000 ] && kill -0 $pid 2> /dev/null; do n=$((n + 1)); done
    else
      sleep "$(awk -v ms=$ms -v p=$pct 'BEGIN { printf "%.3f", ms * p / 100000 }')"
    fi
    kill -$sig $pid 2> /dev/null
    wait $pid
    status=$?
    left=$(leftovers)
    [ -z "$left" ] || { fail "$name, SIG$sig at $pct%: left $left"; rm -rf $left; }
    if [ $status -eq 0 ]; then # done before the signal came: a complete new output
      sums $outputs > before.sums
      continue
    fi
    stopped=$((stopped + 1))
    [ $status -eq $((128 + $(signum $sig))) ] || fail "$name, SIG$sig at $pct%: exit status $status: $(cat err)"
    # (nothing at all when the signal came before the handlers were set;
    # the first word only before export named its subcommand)
    said=$(cat err)
    cmd=${cmd_name:-$name}
    [ -z "$said" ] || [ "$said" = "pseq $cmd: stopped by SIG$sig; its temporary files are removed" ] ||
      [ "$said" = "pseq ${cmd%% *}: stopped by SIG$sig; its temporary files are removed" ] ||
      fail "$name, SIG$sig at $pct%: stderr '$said'"
    intact $outputs || fail "$name, SIG$sig at $pct%: an existing output changed and is not complete"
  done
  [ $stopped -ge 2 ] || fail "$name: only $stopped of 4 runs were stopped by the signal (the others finished first)"
  "$@" > out 2> err || fail "$name: the re-run failed: $(cat err)"
  echo "$name: $ms ms a run; $stopped of 4 runs stopped by a signal"
}

# killed NAME OUT CMD...: kill -9 once a temporary exists (OUT.partial, or
# an image's NAME.tmp-PID); the re-run (CMD has --force) removes each stale
# one, says so, and succeeds.
killed() {
  name=$1 output=$2; shift 2
  start "$@"
  while [ -z "$(leftovers)" ] && kill -0 $pid 2> /dev/null; do :; done
  kill -9 $pid
  wait $pid 2> /dev/null
  left=$(leftovers)
  [ -n "$left" ] || { fail "$name: no temporary after kill -9 (finished first?)"; return; }
  "$@" > out 2> err || fail "$name: the re-run after kill -9 failed: $(cat err)"
  for f in $left; do
    grep -q "^pseq .*: ${f#./}: removed, a stale temporary left by a" err ||
      fail "$name: the re-run did not say it removed $f: $(cat err)"
  done
  [ -z "$(leftovers)" ] || fail "$name: left $(leftovers) after the re-run"
  case $output in *.pseq) "$PSEQ" verify -q "$output" || fail "$name: the re-run's $output does not verify" ;; esac
}

# inputs, each sized for a second or so of work
"$top_builddir/tests/assemble/make-synth" raw.pseq --size 128 --frames 120 > /dev/null || exit 99
"$top_builddir/tests/export/make-fixture" f.pseq --probes 24 --size 384x192 --volume > /dev/null || exit 99
"$top_builddir/tests/render/make-volume" light.pseq 16 64x32 half > /dev/null || exit 99
. "$top_srcdir/tests/safety/scene.sh"
write_scene scene.json light.pseq 64x48 256
inputs=$(sums raw.pseq f.pseq light.pseq)

interrupted assemble asm.pseq "$PSEQ" assemble -q --force --threads 1 raw.pseq asm.pseq
interrupted convert conv.pseq "$PSEQ" convert -q -f f.pseq conv.pseq --codec zstd --level 6
cmd_name="calibrate sphere" interrupted calibrate cal.pseq "$PSEQ" calibrate sphere --force raw.pseq cal.pseq
cmd_name="export exr" interrupted "export exr" "probe.0100.exr probe.0123.exr" \
  "$PSEQ" export exr -f f.pseq -o 'probe.%04d.exr'
cmd_name="export exr" interrupted "export exr --multipart" parts.exr "$PSEQ" export exr -f f.pseq --multipart -o parts.exr
cmd_name="export vdb" interrupted "export vdb" f.vdb "$PSEQ" export vdb -f f.pseq -o f.vdb
interrupted render "r.exr r.png" "$PSEQ" render -q scene.json -o r.exr
interrupted fig9 "fig.png fig-truth.exr" "$PSEQ" fig9 -q --probes 8 --probe-size 16x8 --supersample 1 --size 24x12 \
  --samples 4 -o fig.png

killed assemble asm.pseq "$PSEQ" assemble -q --force --threads 1 raw.pseq asm.pseq
killed convert conv.pseq "$PSEQ" convert -q -f f.pseq conv.pseq --codec zstd --level 6
killed calibrate cal.pseq "$PSEQ" calibrate sphere --force raw.pseq cal.pseq
# In place (no OUT): IN.partial is the temporary; IN itself is untouched.
cp raw.pseq inplace.pseq
killed "assemble in place" inplace.pseq "$PSEQ" assemble -q --force --threads 1 inplace.pseq
killed "export exr" probe.0100.exr "$PSEQ" export exr -f f.pseq -o 'probe.%04d.exr'
killed "export exr --multipart" parts.exr "$PSEQ" export exr -f f.pseq --multipart -o parts.exr
killed "export vdb" f.vdb "$PSEQ" export vdb -f f.pseq -o f.vdb
# render encodes its images in memory and writes each file in one go, so a
# kill -9 rarely finds its temporary: leave one as a killed run would (the
# name pseq_output.h gives, with the pid of a process that has ended).
sh -c 'exit 0' &
dead=$!
wait $dead
: > "big.exr.tmp-$dead.exr"
: > "big.png.tmp-$dead.png"
"$PSEQ" render -q scene.json --size 64x48 --samples 1 -o big.exr > out 2> err || fail "render over stale temporaries: $(cat err)"
for f in "big.exr.tmp-$dead.exr" "big.png.tmp-$dead.png"; do
  [ ! -e "$f" ] || fail "render: the stale $f is still there"
  grep -q "^pseq .*: $f: removed, a stale temporary left by a" err || fail "render did not say it removed $f: $(cat err)"
done

# Without --force a stale .partial is refused, saying what --force does.
cp f.pseq stale.pseq.partial
"$PSEQ" convert f.pseq stale.pseq > out 2> err && fail "convert over a stale .partial without --force succeeded"
grep -q "stale.pseq.partial: left by an interrupted run (no process holds it); --force removes it" err ||
  fail "convert without --force: $(cat err)"
rm -f stale.pseq.partial

# A .partial that a running writer holds is never touched, --force or not.
start "$PSEQ" convert -q -f f.pseq busy.pseq --codec zstd --level 19
n=0
while [ ! -e busy.pseq.partial ] && [ $n -lt 500 ]; do sleep 0.01; n=$((n + 1)); done
"$PSEQ" convert -q -f f.pseq busy.pseq > out2 2> err2 && fail "a second convert to a busy output succeeded"
grep -q "busy.pseq.partial: being written by a running process" err2 || fail "busy output: $(cat err2)"
kill -TERM $pid
wait $pid

# capture record: a signal ends the recording with a finished file
for sig in INT TERM HUP; do
  rm -f rec.pseq
  mkfifo fifo
  "$RAWTOOL" gen --frames 600 --size 96x64 --seed 7 --pace-us 2000 > fifo &
  gen=$!
  start "$PSEQ" capture record rec.pseq --from fifo
  n=0
  while [ ! -e rec.pseq.partial ] && [ $n -lt 500 ]; do sleep 0.01; n=$((n + 1)); done
  sleep 0.3
  kill -$sig $pid
  wait $pid
  status=$?
  kill $gen 2> /dev/null
  wait $gen 2> /dev/null
  rm -f fifo
  [ $status -eq 0 ] || fail "capture record, SIG$sig: exit status $status: $(cat err)"
  grep -q "(stopped by a signal)" out || fail "capture record, SIG$sig: the summary does not say so: $(cat out)"
  [ -z "$(leftovers)" ] || fail "capture record, SIG$sig: left $(leftovers)"
  "$PSEQ" verify -q rec.pseq || fail "capture record, SIG$sig: the file does not verify"
  "$RAWTOOL" check rec.pseq --frames 600 --size 96x64 --seed 7 > check ||
    fail "capture record, SIG$sig: frames differ from what was sent"
  grep -q "^frames [1-9]" check || fail "capture record, SIG$sig: no frames kept: $(cat check)"
done
# ... and after kill -9 it keeps the .partial, refuses, and names the recovery
"$RAWTOOL" gen --frames 600 --size 96x64 --seed 7 > stream.raw
mkfifo fifo
"$RAWTOOL" gen --frames 600 --size 96x64 --seed 7 --pace-us 2000 > fifo &
gen=$!
start "$PSEQ" capture record rec.pseq --force --from fifo
n=0
while [ ! -e rec.pseq.partial ] && [ $n -lt 500 ]; do sleep 0.01; n=$((n + 1)); done
sleep 0.3
kill -9 $pid
wait $pid 2> /dev/null
kill $gen 2> /dev/null
wait $gen 2> /dev/null
rm -f fifo
if [ -e rec.pseq.partial ]; then
  kept=$(cksum < rec.pseq.partial)
  "$PSEQ" capture record rec.pseq --force --from stream.raw > out 2> err && fail "capture record over its .partial succeeded"
  [ "$(wc -l < err)" -eq 1 ] || fail "capture record refusal is not one line: $(cat err)"
  grep -q "rec.pseq.partial: .*run 'pseq recover rec.pseq.partial rec-recovered.pseq'" err ||
    fail "capture record does not name the recovery: $(cat err)"
  [ "$(cksum < rec.pseq.partial)" = "$kept" ] || fail "capture record changed the .partial it refused"
  "$PSEQ" recover rec.pseq.partial rec-recovered.pseq > out 2> err || fail "the named recovery failed: $(cat err)"
  "$RAWTOOL" check rec-recovered.pseq --frames 600 --size 96x64 --seed 7 > check || fail "recovered frames differ"
else
  fail "capture record: no .partial after kill -9"
fi

[ "$(sums raw.pseq f.pseq light.pseq)" = "$inputs" ] || fail "an input changed"
[ $fails -eq 0 ] || { echo "$fails failure(s)"; exit 1; }
exit 0
