#!/bin/sh
# limits.sh — issue 12 item 4: an absurd size in any option that sets one is
# refused before any work, with the figures in one line (memory against
# --max-memory, the output against the free space of its folder), and no
# output or temporary left. Each run is under `ulimit -v` (1.5 GB of address
# space): a command that started allocating what it was asked for would die
# of it (std::bad_alloc, "out of memory") instead of refusing with the
# figures, so a pass proves the refusal came first.
. "$top_srcdir/tests/cli/lib.sh"
MAKE_SYNTH="$top_builddir/tests/assemble/make-synth"
MAKE_FIXTURE="$top_builddir/tests/export/make-fixture"
MAKE_VOLUME="$top_builddir/tests/render/make-volume"
"$MAKE_SYNTH" s.pseq --size 32 --frames 30 || exit 99
"$MAKE_FIXTURE" f.pseq --probes 6 --size 1024x512 --volume || exit 99
"$MAKE_VOLUME" light.pseq 8 64x32 half || exit 99
cat > scene.json <<'EOS'
{
  "probeseq_render": 1,
  "camera": { "type": "perspective", "fov": 50, "position": [0.7, 0.35, 0.0], "look_at": [0, 0, 0],
              "up": [0, 1, 0], "width": 16, "height": 12 },
  "light": { "file": "light.pseq", "mode": "nearest" },
  "materials": { "white": { "type": "diffuse", "color": [0.7, 0.7, 0.7] } },
  "objects": [ { "type": "sphere", "center": [0, 0, 0], "radius": 0.1, "material": "white" } ],
  "render": { "samples": 1, "max_depth": 1, "seed": 1, "threads": 1, "frames": [0, 0] }
}
EOS

# The address-space limit that proves no big allocation is made. The
# sanitizers reserve terabytes of shadow address space, which ulimit -v
# forbids: there their allocator's own limit proves the same (a larger
# allocation aborts).
if ldd "$PSEQ" | grep -q 'libasan'; then
  bounded() { ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}malloc_limit_mb=1500" "$@"; }
else
  bounded() { ( ulimit -v 1500000; exec "$@" ); }
fi

# refused WHAT CMD...: exit 1, one line with the figures, no output made
refused() {
  what=$1; shift
  bounded "$@" >out 2>err
  status=$?
  [ "$status" -eq 1 ] || { fail "$what: exited $status, expected 1: $(cat err)"; return; }
  [ "$(wc -l < err)" -eq 1 ] || fail "$what: stderr is not one line: $(cat err)"
  grep -Eq '^pseq [a-z0-9 ]+: needs [0-9.]+ [kMGTPE]?B (of memory; the limit is|for .*; [0-9.]+ [kMGTPE]?B free on)' err ||
    fail "$what: not the pre-flight line: $(cat err)"
  for f in o.pseq c.pseq x.pseq a.vdb v.png out.exr out.png *.partial *tmp-* p.*.exr; do
    [ -e "$f" ] && fail "$what: left $f"
  done
}

refused "assemble --size (memory)" "$PSEQ" assemble s.pseq o.pseq --size 32768x16384 -q
refused "assemble --size (disk)" "$PSEQ" assemble s.pseq o.pseq --size 32768x16384 --max-memory 1000T -q
refused "export vdb --spacing" "$PSEQ" export vdb f.pseq -o a.vdb --spacing 0.0000001
refused "export vdb --directions" "$PSEQ" export vdb f.pseq -o a.vdb --lighting --directions 32768x32768
refused "export exr --size" "$PSEQ" export exr f.pseq -o p.%04d.exr --size 32768x32768
refused "render --size" "$PSEQ" render -q scene.json -o out.exr --size 65536x65536
refused "render --tile" "$PSEQ" render -q scene.json -o out.exr --size 65536x65536 --tile 0/2
refused "render --assemble" "$PSEQ" render -q scene.json -o out.exr --size 65536x65536 --assemble 4
refused "convert --size" "$PSEQ" convert f.pseq c.pseq --size 32768x16384
refused "convert --spacing" "$PSEQ" convert f.pseq c.pseq --spacing 0.0000001
refused "capture simulate --frames" "$PSEQ" capture simulate x.pseq --size 8192 --frames 10000000
refused "capture simulate --truth-size" "$PSEQ" capture simulate x.pseq --truth-size 8192x8192 --frames 1000000
refused "capture record --max-size" "$PSEQ" capture record x.pseq --max-size 65536x65536 --from /dev/null
refused "fig9 --probes --probe-size" "$PSEQ" fig9 -q --probes 100000 --probe-size 16384x8192 -o v.png
refused "fig9 --size" "$PSEQ" fig9 -q --size 16384x16384 --volume f.pseq -o v.png
refused "fig7 --probes --probe-size" "$PSEQ" fig7 -q --probes 100000 --probe-size 16384x8192 -o v.png
refused "fig7 --size" "$PSEQ" fig7 -q --size 16384x16384 --volume f.pseq -o v.png

# --max-memory lowers the limit and names itself; a bad SIZE is a usage error
expect 1 "$PSEQ" export vdb f.pseq -o a.vdb --max-memory 1M
grep_err 'the limit is 1.0 MB (--max-memory;'
[ ! -e a.vdb ] || fail "a refused export wrote a.vdb"
expect 2 "$PSEQ" export vdb f.pseq -o a.vdb --max-memory lots
grep_err "max-memory: 'lots' is not a size"
# --yes goes past the limit: the small export then succeeds
expect 0 "$PSEQ" export vdb f.pseq -o a.vdb --max-memory 1M --yes
[ -s a.vdb ] || fail "--yes: no a.vdb"
# a sensible request is not refused
expect 0 "$PSEQ" assemble s.pseq ok.pseq --size 64x32 -q
finish
