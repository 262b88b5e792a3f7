#!/bin/sh
# pseq plan: the paper's numbers (Eq. 1, the rolling schedule, the on-sensor
# selection, the dynamic range), the Fig. 5 plot as PNG and SVG, JSON output
# checked by Python, and bad input: one line naming the problem, exit 2 (or 1
# for a missing file), no plot left behind.
set -u
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$PSEQ" plan --help | grep -q 'usage: pseq plan' || fail "--help"

"$PSEQ" plan > "$tmp/out" || fail "plan exited $?"
for want in \
    'T_c = H \* 9.6 us                 = 4.9152 ms' \
    'N \* T_d = 16.777 ms' \
    'sum_j T_p,j = sum_j max(T_c, T_j)  = 103.49 ms' \
    'T_f = 39.322 ms, bound by the A/D converters  ->  25.43 frames per second; rows start 76.8 us apart' \
    '4 x 8 + 4 = 36 bits, sent as 16-bit words: 48 bits per pixel instead of 64, saving 25.0%' \
    '8 + log2(148 ms / 2 us) = 24.18 bits = 24.18 f-stops, 1.89e+07 : 1' \
    'the readouts span 16.18 f-stops, 2.00 to 2.62 f-stops apart'; do
    grep -q "$want" "$tmp/out" || fail "missing: $want"
done
# At the paper's 25 fps a camera sends 0.315 Gb/s (section 4.1).
"$PSEQ" plan --fps 25 | grep -q 'at 25.00 fps: link 0.3146 Gb/s per camera' || fail "--fps 25 link rate"

# Fig. 5 as PNG and SVG.
"$PSEQ" plan --plot "$tmp/fig5" > /dev/null || fail "--plot exited $?"
head -c 8 "$tmp/fig5.png" | od -An -c | grep -q 'P   N   G' || fail "fig5.png is not a PNG"
grep -q '<svg' "$tmp/fig5.svg" || fail "fig5.svg is not SVG"
[ "$(ls "$tmp" | grep -c tmp-)" = 0 ] || fail "temporary files left"

# JSON, read by Python.
"$PSEQ" plan --json > "$tmp/plan.json" || fail "--json exited $?"
"$PYTHON3_SYSTEM" - "$tmp/plan.json" <<'PY' || fail "JSON figures"
import json, math, sys
p = json.load(open(sys.argv[1]))
assert abs(p["rolling"]["fps"] * 8 * 512 * 9.6e-6 - 1) < 1e-8
assert abs(p["eq1"]["t_c_s"] - 512 * 9.6e-6) < 1e-15
assert abs(p["dynamic_range"]["bits"] - (8 + math.log2(4 * 37000 / 2))) < 1e-9
assert p["bandwidth"]["sent_bits"] == 48 and p["bandwidth"]["raw_bits"] == 64
assert len(p["readouts"]) == 8
PY

# Another configuration from options: no pairs, 12 bits, a DSLR-like set.
"$PSEQ" plan --readouts 10,100,1000,10000 --bits 12 --size 640x480 > "$tmp/other" || fail "options"
grep -q '4 readouts x 12 bits = 48 bits per pixel' "$tmp/other" || fail "12-bit configuration"
grep -q '12 + log2(10 ms / 10 us) = 21.97 bits' "$tmp/other" || fail "12-bit range"

# A rig file.
cat > "$tmp/rig.json" <<'J'
{"probeseq_rig": 1, "sensor": {"height": 256, "adc_row_us": 19.2}}
J
"$PSEQ" plan --rig "$tmp/rig.json" | grep -q 'T_f = 39.322 ms, bound by the A/D' || fail "rig file"

# Bad input.
expect() { # status, pattern, command...
    st=$1; pat=$2; shift 2
    "$@" > "$tmp/o" 2> "$tmp/e"; got=$?
    [ "$got" = "$st" ] || fail "$* exited $got, wanted $st"
    head -n 1 "$tmp/e" | grep -q "^pseq plan: .*$pat" || fail "$*: stderr '$(head -n 1 "$tmp/e")'"
    [ -s "$tmp/o" ] && fail "$*: wrote to stdout"
    return 0
}
expect 2 "unknown option '--bogus'" "$PSEQ" plan --bogus
expect 2 "readout 1: time x gain must increase" "$PSEQ" plan --readouts 5,2
expect 2 "'5,x' is not a list" "$PSEQ" plan --readouts 5,x
expect 2 "3 gains for 8 readouts" "$PSEQ" plan --gains 1,2,3
expect 2 "pair 0: readout 9 does not exist" "$PSEQ" plan --pairs 0-9
expect 2 "at most 25.43 frames per second" "$PSEQ" plan --fps 30
expect 2 "'--size'.*\|--size: '0x5'" "$PSEQ" plan --size 0x5
expect 1 "$tmp/missing.json: No such file" "$PSEQ" plan --rig "$tmp/missing.json"
echo '{"probeseq_rig": 1, "sensor": {"bitz": 8}}' > "$tmp/bad.json"
expect 1 "$tmp/bad.json: sensor.bitz: unknown key" "$PSEQ" plan --rig "$tmp/bad.json"
expect 1 "$tmp/nodir/f.png" "$PSEQ" plan --json --plot "$tmp/nodir/f"
exit 0
