#!/bin/sh
# full-disk.sh — every command that writes, on a disk that fills up or fails
# (issue 12, item 1). tests/fault/fault.c, preloaded, fails the writes
# (ENOSPC, EIO), the fsyncs or the closes of the output's files after N
# bytes, N taken from the size of the good output: at once, half-way and at
# its last byte. Each run must exit non-zero with one line naming the file
# and the reason, leave no temporary, and leave an existing output as it
# was (or none, when there was none). A case whose output never reaches the
# faulty bytes does not count, but every fault kind must have fired.
. "$top_srcdir/tests/cli/lib.sh"
shim="$top_builddir/tests/fault/.libs/pseq-fault.so"
[ -f "$shim" ] || { echo "no $shim"; exit 99; }
# A preload cannot come before the sanitizers' runtime: nothing to test there.
ldd "$PSEQ" | grep -q 'libasan\|libubsan' && { echo "sanitizer build: skipped"; exit 77; }
LD_PRELOAD="$shim" "$PSEQ" --version > /dev/null 2>&1 || { echo "the shim does not load"; exit 99; }
. "$top_srcdir/tests/cli/inputs.sh"
sed -e "s#\"hdri/studio.exr\"#\"$top_srcdir/data/hdri/studio.exr\"#" "$top_srcdir/data/sim-scene.json" > sim-scene.json
mkdir before
fired_write=0 fired_fsync=0 fired_close=0

# check_run WHAT OUT: the last run met a fault in OUT's files
check_run() {
  [ "$status" -ne 0 ] || fail "$1: exit 0 on a failing disk"
  [ "$(wc -l < err)" -eq 1 ] || fail "$1: stderr is not one line: $(cat err)"
  grep -q -- "$2" err || fail "$1: the message does not name $2: $(cat err)"
  grep -q -- "$reason" err || fail "$1: the message does not say '$reason': $(cat err)"
  left=$(ls -a | grep -E '\.partial|tmp' | grep -v '^before$')
  [ -z "$left" ] || { fail "$1: temporaries left: $left"; rm -f $left; }
}

# fault_case [-few] OUT PATTERN CMD...: CMD writes OUT (and what PATTERN
# matches), replacing an existing OUT when it has its --force. A fault is
# WHAT_AFTER_ERRNO[_fresh] (fresh: no OUT before). -few: one fault, for
# slow commands whose writer other cases cover in full.
fault_case() {
  faults="write_0_ENOSPC write_half_EIO write_last_ENOSPC fsync_0_EIO close_0_EIO write_0_ENOSPC_fresh"
  [ "$1" = -few ] && { faults="write_half_ENOSPC"; shift; }
  out=$1 pattern=$2; shift 2
  [ -n "${FAULT_TIMES:-}" ] && date +"%s.%N $*" >&2
  case "$*" in *"${FAULT_ONLY:-}"*) ;; *) return ;; esac  # FAULT_ONLY=WORDS: only the cases that have them
  rm -f "$out"
  run "$@"
  [ "$status" -eq 0 ] && [ -s "$out" ] || { fail "'$*' without a fault: exit $status: $(cat err)"; return; }
  cp "$out" "before/$out"
  size=$(wc -c < "$out") fired=0
  for fault in $faults; do
    on=${fault%%_*} rest=${fault#*_}; n=${rest%%_*} rest=${rest#*_}; e=${rest%%_*}
    case $n in half) n=$((size / 2)) ;; last) n=$((size - 1)) ;; esac
    case $e in ENOSPC) reason="No space left on device" ;; *) reason="Input/output error" ;; esac
    case $fault in *fresh) rm -f "$out" ;; *) cp "before/$out" "$out" ;; esac
    rm -f log
    run env PSEQ_FAULT_PATH="$pattern" PSEQ_FAULT_AFTER=$n PSEQ_FAULT_ON=$on PSEQ_FAULT_ERRNO=$e \
      PSEQ_FAULT_LOG="$PWD/log" LD_PRELOAD="$shim" "$@"
    [ -s log ] || continue  # this output never got that far, or is never synced
    eval "fired_$on=1"; fired=1
    check_run "'$*' ($fault)" "$out"
    case $fault in
      *fresh) [ -e "$out" ] && fail "'$*' ($fault): $out appeared" ;;
      *) cmp -s "$out" "before/$out" || fail "'$*' ($fault): $out changed" ;;
    esac
  done
  [ $fired = 1 ] || fail "'$*': no fault reached $out (pattern $pattern)"
  rm -f "$out" "before/$out"
}

fault_case out.pseq 'out.pseq*' "$PSEQ" assemble -q --force sim.pseq out.pseq
fault_case -few out.png 'out*.png' "$PSEQ" assemble -q --force --png out.png sim.pseq asm.pseq
fault_case out.pseq 'out.pseq*' "$PSEQ" convert -f vol.pseq out.pseq
fault_case out.exr 'out.exr*' "$PSEQ" export exr -f vol.pseq -o out.exr --frames 100
fault_case out.exr 'out.exr*' "$PSEQ" export exr -f vol.pseq -o out.exr --multipart
fault_case out.vdb 'out.vdb*' "$PSEQ" export vdb -f vol.pseq -o out.vdb
fault_case out.vdb 'out.vdb*' "$PSEQ" export vdb -f vol.pseq -o out.vdb --lighting --voxel 0.05 --radius 0.1
fault_case -few out.exr 'out*.exr' "$PSEQ" render -q scene.json -o out.exr
fault_case -few out.png 'out*.png' "$PSEQ" render -q scene.json -o out.exr
fault_case -few out.pseq 'out.pseq*' "$PSEQ" import --force out.pseq probe.exr --mapping latlong
fault_case -few out.pseq 'out.pseq*' "$PSEQ" capture simulate -q --force --size 32 --frames 2 --supersample 1 \
  --truth-size 32x16 out.pseq
fault_case out.pseq 'out.pseq*' "$PSEQ" capture record --force out.pseq --from stream.raw
fault_case out.pseq 'out.pseq*' "$PSEQ" recover --force vol.pseq out.pseq
fault_case -few out.pseq 'out.pseq*' "$PSEQ" calibrate rotation --force sim.pseq out.pseq
fault_case out.png 'out.png*' "$PSEQ" plan --plot out
fault_case out.svg 'out.svg*' "$PSEQ" plan --plot out
fault_case -few out.png 'out*.png*' "$PSEQ" fig9 -q --scene sim-scene.json --probes 4 --probe-size 16x8 --supersample 1 \
  --size 16x8 --samples 1 -o out.png

# standard output on a full device (info --json, plan --json write nowhere else)
for args in "info --json vol.pseq" "info vol.pseq" "plan --json" "verify vol.pseq"; do
  $PSEQ $args > /dev/full 2> err
  [ $? -ne 0 ] || fail "'pseq $args > /dev/full' exited 0"
  grep -q "standard output: No space left on device" err || fail "'pseq $args > /dev/full': $(cat err)"
done

[ "$fired_write$fired_fsync$fired_close" = 111 ] || fail "a fault kind never fired: write $fired_write fsync $fired_fsync close $fired_close"
finish
