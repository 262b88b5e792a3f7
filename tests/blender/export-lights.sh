#!/bin/sh
# export-lights.sh — `pseq export lights` (no Blender needed): the JSON's
# axis and slices, the far-field world (read with OpenImageIO) equal to the
# mean of the exported probes wherever no source is near, bad input, a
# request too big and a full disk in one line naming the file or option
# with exit 1 or 2, and nothing written then.
set -u
: "${PSEQ:?}" "${top_builddir:?}"
py="${PYTHON3_SYSTEM:-/usr/bin/python3}"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/pseq-export-lights.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
# expect STATUS PATTERN COMMAND...: exit status and a one-line stderr matching PATTERN
expect() {
  want=$1 pattern=$2; shift 2
  "$@" > out.txt 2> err.txt; got=$?
  [ "$got" = "$want" ] || fail "$* exited $got, not $want"
  grep -q -- "$pattern" err.txt || { fail "$*: stderr lacks '$pattern'"; cat err.txt; }
}

"$top_builddir/tests/render/make-volume" v.pseq 48 128x64 half spot > /dev/null || { echo "FAIL: make-volume"; exit 1; }
"$top_builddir/tests/render/make-volume" --empty empty.pseq || exit 1
"$PSEQ" export lights v.pseq -o lights.json --world far.exr > out.txt || fail "export lights"
cat out.txt
grep -q "lights.json: 1 compact source, 48 slices; far field in far.exr" out.txt || fail "summary line"
mkdir probes
"$PSEQ" export exr --volume --float v.pseq -o 'probes/p.%04d.exr' > /dev/null || fail "export exr --volume"
"$py" - lights.json far.exr probes <<'PY' || fail "lights.json or far.exr"
import glob, json, math, sys
import numpy as np, OpenImageIO as oiio
d = json.load(open(sys.argv[1]))
def read(path):
    i = oiio.ImageInput.open(path)
    spec, px = i.spec(), np.asarray(i.read_image("float"), dtype=float)
    i.close()
    return spec, px
problems = []
if d["probeseq_lights"] != 1 or d["up"] != "y" or len(d["slices"]) != 48 or d["world"] != "far.exr":
    problems.append("header fields")
zs = [s["z"] for s in d["slices"]]
if zs != sorted(zs) or abs(zs[0] - d["axis"]["z_first"]) > 1e-9 or abs(zs[-1] - d["axis"]["z_last"]) > 1e-9:
    problems.append("slice z")
spec, far = read(sys.argv[2])
kind = spec.getattribute("textureformat")  # OpenImageIO's name for the envmap attribute
if (spec.width, spec.height, spec.nchannels) != (128, 64, 3) or kind != "LatLong Environment":
    problems.append(f"far.exr is {spec.width}x{spec.height}x{spec.nchannels}, {kind}")
probes = np.stack([read(p)[1] for p in sorted(glob.glob(sys.argv[3] + "/p.*.exr"))])
mean = probes.mean(axis=0)
# latlong texel directions (OpenEXR orientation, spec/conventions.md §4)
h, w = far.shape[:2]
v, u = (np.arange(h)[:, None] + 0.5) / h, (np.arange(w)[None, :] + 0.5) / w
lat, lon = math.pi * (0.5 - v), 2 * math.pi * (0.5 - u)
dirs = np.stack([np.sin(lon) * np.cos(lat) * np.ones_like(u), np.sin(lat) * np.ones_like(u),
                 np.cos(lon) * np.cos(lat)], axis=-1)
# directions more than 0.8 rad away from the lamp seen from anywhere on the path
src = np.array(d["sources"][0]["position"])
far_from_lamp = np.ones((h, w), bool)
for s in d["slices"]:
    to = src - np.array(s["position"]); to /= np.linalg.norm(to)
    far_from_lamp &= dirs @ to < math.cos(0.8)
err = np.abs(far[far_from_lamp] - mean[far_from_lamp]).max() / mean[far_from_lamp].mean()
print(f"far field vs the probes' mean away from the lamp ({far_from_lamp.sum()} texels): {err:.2e} relative")
if not err < 1e-3:
    problems.append(f"far field differs from the probes' mean by {err}")
# where the lamp is, the far field must not hold it: no brighter than the
# walls (the probes' mean away from the lamp), where the probes' mean is
walls, mean_peak = mean[far_from_lamp].max(), mean.max()
print(f"brightest: far field {far.max():.3g}, walls {walls:.3g}, the probes' mean {mean_peak:.3g}")
if far.max() > 1.5 * walls:
    problems.append(f"far field keeps the lamp: {far.max()} against walls of {walls}")
print("problems:", problems or "none")
sys.exit(1 if problems else 0)
PY

expect 2 "no FILE given" "$PSEQ" export lights
expect 2 "no output given (-o)" "$PSEQ" export lights v.pseq
expect 2 "unknown option '--bogus'" "$PSEQ" export lights --bogus v.pseq -o x.json
expect 2 "--world needs a value" "$PSEQ" export lights v.pseq -o x.json --world
expect 2 "\-\-sources: '9'" "$PSEQ" export lights v.pseq -o x.json --sources 9
expect 2 "\-\-world and -o name the same file" "$PSEQ" export lights v.pseq -o x.json --world x.json
expect 2 "is the input v.pseq" "$PSEQ" export lights v.pseq -o v.pseq -f
expect 1 "lights.json exists" "$PSEQ" export lights v.pseq -o lights.json
expect 1 "far.exr exists" "$PSEQ" export lights v.pseq -o new.json --world far.exr
expect 1 "/missing/x.json" "$PSEQ" export lights v.pseq -o /missing/x.json
expect 1 "empty.pseq: has no probe volume" "$PSEQ" export lights empty.pseq -o x.json
expect 1 "needs .* of memory; the limit is 1.0 GB" "$PSEQ" export lights v.pseq -o x.json --world x.exr \
  --world-size 32768x16384 --max-memory 1G
expect 2 "\-\-max-memory: '1x'" "$PSEQ" export lights v.pseq -o x.json --max-memory 1x
printf 'junk' > junk.pseq
expect 1 "junk.pseq: " "$PSEQ" export lights junk.pseq -o x.json
# a full disk under either output: one line, neither file (tests/fault/fault.c;
# a preload cannot come before a sanitizer build's runtime, as full-disk.sh says)
shim="$top_builddir/tests/fault/.libs/pseq-fault.so"
faults="full.json full.exr"
ldd "$PSEQ" | grep -q 'libasan\|libubsan' && { echo "sanitizer build: the full-disk part skipped"; faults=; }
for target in $faults; do
  expect 1 "$target: .*No space left on device" env PSEQ_FAULT_PATH="$target*" PSEQ_FAULT_AFTER=100 \
    LD_PRELOAD="$shim" "$PSEQ" export lights v.pseq -o full.json --world full.exr
  [ ! -e full.json ] && [ ! -e full.exr ] || fail "a full disk under $target left an output"
done
[ ! -e x.json ] && [ ! -e x.exr ] && [ ! -e new.json ] || fail "a failed run left an output"
ls ./*.tmp-* 2> /dev/null && fail "temporaries left"
"$PSEQ" export lights v.pseq -o lights.json --world far.exr -f > /dev/null || fail "--force does not replace"
"$PSEQ" export lights --help | grep -q "usage: pseq export lights" || fail "--help"
[ "$fails" = 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "export-lights: ok"
