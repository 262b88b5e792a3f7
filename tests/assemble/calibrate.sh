#!/bin/sh
# tests/assemble/calibrate.sh — pseq calibrate recovers the simulator's true
# calibration from the captures alone. Each input is the simulator's file
# with the quantity to estimate spoiled (tests/assemble/perturb-calib):
#  - sphere: centres moved by (3, −2) px and radii by +2 px, and no start at
#    all; captures of a checkered room (a calibration target: a perfect
#    mirror's outline shows only where the texture of the scene behind the
#    sphere ends), 256×256 and the paper's 512×512: within 0.25 px; and
#    perspective viewing, 256×256, of a finer checker (there the camera sees
#    the background itself just outside the outline, and with the room's
#    11° squares one square can fill both sides of it, so that the texture
#    ends short of the outline): within 0.25 px;
#  - rotation: alignments set to the identity (the cameras are ±5° apart);
#    the checkered room: within 0.25 px; the Fig. 9 scene, whose near walls
#    and floor the cameras see with parallax: within 0.25 px as well;
#  - dark and flat: removed; 16 dark frames with exposure stacks and 16
#    frames of a uniform field: dark offsets within 0.2 DN RMS (read noise
#    0.35 DN), flat field within 0.5 % RMS (true PRNU 1 %).
# Then the repaired file assembles, and bad input (no stacks) is refused.
set -u
: "${PSEQ:?}" "${top_builddir:?}" "${top_srcdir:?}"
T="$top_builddir/tests/assemble"
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
fail=0
bad() { printf 'FAIL: %s\n' "$*"; fail=1; }
sim() { "$PSEQ" capture simulate -q --force --truth none "$@" || bad "simulate $*"; }

"$T/make-checker" "$tmp/checker.exr" || exit 1
cat > "$tmp/checker.json" <<JSON
{ "probeseq_scene": 1, "name": "checkered room", "environment": { "file": "checker.exr" },
  "path": { "start": [0.0, 0.0, -0.35], "end": [0.0, 0.0, 0.35] }, "objects": [] }
JSON
cat > "$tmp/dark.json" <<JSON
{ "probeseq_scene": 1, "name": "no light", "environment": { "color": [0, 0, 0] },
  "path": { "start": [0.0, 0.0, -0.35], "end": [0.0, 0.0, 0.35] }, "objects": [] }
JSON
cat > "$tmp/flat.json" <<JSON
{ "probeseq_scene": 1, "name": "uniform field", "environment": { "color": [0.3, 0.3, 0.3] },
  "path": { "start": [0.0, 0.0, -0.35], "end": [0.0, 0.0, 0.35] }, "objects": [] }
JSON

# Sphere: TRUE NAME PERTURBATION; a radius of −1000 px leaves no start.
sphere() {
    "$T/perturb-calib" "$1" "$tmp/$2.pseq" --sphere "$3" || bad "perturb $2"
    "$PSEQ" calibrate sphere --no-sync "$tmp/$2.pseq" "$tmp/$2-est.pseq" > /dev/null || bad "calibrate sphere ($2)"
    "$T/check-calib" sphere "$1" "$tmp/$2-est.pseq" 0.25 || bad "sphere ($2): not within 0.25 px"
}
sim --scene "$tmp/checker.json" --size 256 --frames 4 "$tmp/room.pseq"
sphere "$tmp/room.pseq" room-sphere 3,-2,2
"$PSEQ" verify -q "$tmp/room-sphere-est.pseq" || bad "sphere: output does not verify"
sphere "$tmp/room.pseq" room-nostart 0,0,-1000
sim --scene "$tmp/checker.json" --size 512 --frames 1 "$tmp/room512.pseq"
sphere "$tmp/room512.pseq" room512-sphere 3,-2,2
mkdir "$tmp/fine" && "$T/make-checker" "$tmp/fine/checker.exr" 128 && cp "$tmp/checker.json" "$tmp/fine/" || exit 1
sim --scene "$tmp/fine/checker.json" --size 256 --frames 1 --view perspective "$tmp/persp.pseq"
sphere "$tmp/persp.pseq" persp-sphere 3,-2,2

# Rotation: the room, and the Fig. 9 scene.
"$T/perturb-calib" "$tmp/room.pseq" "$tmp/room-rot.pseq" --no-alignment || bad "perturb"
"$PSEQ" calibrate rotation --no-sync "$tmp/room-rot.pseq" "$tmp/room-rot-est.pseq" || bad "calibrate rotation"
"$T/check-calib" rotation "$tmp/room.pseq" "$tmp/room-rot-est.pseq" 0.25 || bad "rotation (room): not within 0.25 px"
# its provenance names the input by content (spec/format.md §6.1, revision 2)
"$PSEQ" info --json "$tmp/room-rot-est.pseq" > "$tmp/info.json" || bad "info of the calibrated file"
/usr/bin/python3 - "$tmp/info.json" "$tmp/room-rot.pseq" <<'PY' || bad "calibrate's provenance: no input_digests line for its input"
import json, re, sys
prov = [p for p in json.load(open(sys.argv[1]))["provenance"] if p.get("tool") == "pseq calibrate"]
lines = prov[-1]["input_digests"].split("\n") if prov and "input_digests" in prov[-1] else []
sys.exit(0 if lines == [l for l in lines if re.fullmatch(r"xxh3-128:[0-9a-f]{32} " + re.escape(sys.argv[2]), l)] and len(lines) == 1 else 1)
PY
sim --size 128 --frames 6 "$tmp/fig9.pseq"
"$T/perturb-calib" "$tmp/fig9.pseq" "$tmp/fig9-rot.pseq" --no-alignment || bad "perturb"
"$PSEQ" calibrate rotation --no-sync "$tmp/fig9-rot.pseq" "$tmp/fig9-rot-est.pseq" || bad "calibrate rotation (fig9)"
"$T/check-calib" rotation "$tmp/fig9.pseq" "$tmp/fig9-rot-est.pseq" 0.25 || bad "rotation (fig9): not within 0.25 px"

# Dark and flat; in place, then assembly works with the result.
sim --scene "$tmp/dark.json" --size 64 --frames 16 --stacks "$tmp/dark.pseq"
sim --scene "$tmp/flat.json" --size 64 --frames 16 "$tmp/flat.pseq"
sim --size 64 --frames 3 "$tmp/target.pseq"
"$T/perturb-calib" "$tmp/target.pseq" "$tmp/repaired.pseq" --no-dark-flat || bad "perturb"
"$PSEQ" calibrate dark-flat --no-sync --dark "$tmp/dark.pseq" --flat "$tmp/flat.pseq" "$tmp/repaired.pseq" ||
    bad "calibrate dark-flat"
"$T/check-calib" dark-flat "$tmp/target.pseq" "$tmp/repaired.pseq" 0.2 0.005 || bad "dark-flat: not within tolerance"
"$PSEQ" assemble -q --no-sync "$tmp/repaired.pseq" "$tmp/repaired-out.pseq" || bad "assemble after dark-flat"

# Bad input: dark frames without stacks; a usage error.
"$PSEQ" calibrate dark-flat --dark "$tmp/flat.pseq" "$tmp/target.pseq" "$tmp/x.pseq" 2> "$tmp/err"
[ $? -eq 1 ] || bad "dark without stacks: not exit status 1"
grep -q "no exposure stacks from camera 0" "$tmp/err" || bad "dark without stacks: $(cat "$tmp/err")"
[ ! -e "$tmp/x.pseq" ] || bad "dark without stacks: an output appeared"
"$PSEQ" calibrate spin "$tmp/target.pseq" 2> /dev/null; [ $? -eq 2 ] || bad "unknown estimator: not exit status 2"
exit $fail
