#!/bin/sh
# import-assemble.sh — mirror-ball sequences rendered by the independent
# brute-force fixture (mirror-fixture render: ray–sphere intersection and
# reflection per pixel, supersampled), imported with `pseq import`, assembled
# and exported as world-frame latlong probes, then graded against the
# environment by the fixture: the angular offset of each sharp spot's
# centroid (< 0.1 output texel) and the image RMSE against the environment
# averaged over each texel by the fixture itself (perspective no worse than
# 1.2× orthographic). Orthographic and perspective, inscribed, off-centre,
# non-inscribed and rolled rigs, the analytic environment and data/hdri/studio.exr;
# case "issue" is issue 11's failing one (128×128, R 0.025 m, D 0.35 m,
# fov 2·asin(R/D)). Prints one line of figures per case.
# shellcheck source=common.sh
. "${top_srcdir:?}/tests/accuracy/common.sh"
OUT_SIZE=192x96

# run NAME "FIXTURE-OPTIONS" "IMPORT-OPTIONS" "COMPARE-OPTIONS": prints the figures, keeps them in $tmp/NAME.txt.
run() {
    name=$1
    mkdir -p "$tmp/$name"
    # shellcheck disable=SC2086
    if ! "$FIXTURE" render "$tmp/$name" --frames 5 $2 ||
        ! "$PSEQ" import "$tmp/$name.pseq" "$tmp/$name/ball_%04d.exr" --mapping mirror-ball \
            --tracking "$tmp/$name/track.csv" --pixel float $3 > /dev/null ||
        ! "$PSEQ" assemble "$tmp/$name.pseq" "$tmp/$name-a.pseq" --size $OUT_SIZE --pixel float -q --no-sync ||
        ! "$PSEQ" export exr "$tmp/$name-a.pseq" --volume -o "$tmp/$name/out.%04d.exr" --float > /dev/null; then
        echo "$name: the pipeline failed"
        fail=1
        return
    fi
    status=0
    # shellcheck disable=SC2086
    "$FIXTURE" compare-env "$tmp/$name"/out.*.exr $4 > "$tmp/$name.txt" || status=$?
    printf '%-10s %s\n' "$name:" "$(cat "$tmp/$name.txt")"
    if [ $status -ne 0 ]; then
        echo "$name: beyond the limits ($4)"
        fail=1
    fi
    rm -rf "$tmp/$name" "$tmp/$name.pseq" "$tmp/$name-a.pseq"
}
rmse() { sed -n 's/.*relative RMSE (max) \([0-9.]*\).*/\1/p' "$tmp/$1.txt"; }
# no_worse A B: case A's RMSE at most 1.2 times case B's.
no_worse() {
    a=$(rmse "$1") b=$(rmse "$2")
    if [ -z "$a" ] || [ -z "$b" ] || ! awk -v a="$a" -v b="$b" 'BEGIN { exit !(a <= 1.2 * b) }'; then
        echo "$1: RMSE ${a:-?} is more than 1.2 times $2's ${b:-?}"
        fail=1
    fi
}

SPOTS="--max-texels 0.1"
R=0.025
run ortho "--sphere-radius $R" "--sphere-radius $R" "$SPOTS"
run issue "--view perspective --sphere-radius $R --distance 0.35" \
    "--view perspective --sphere-radius $R --distance 0.35" "$SPOTS"
no_worse issue ortho
run ortho-off "--size 160x120 --center 90,55 --radius 50 --sphere-radius $R --roll 30 --roll-step 7" \
    "--center 90,55 --radius 50 --sphere-radius $R" "$SPOTS"
run persp-off "--view perspective --size 160x120 --center 70,62 --radius 54 --sphere-radius $R --distance 0.3 \
    --roll -25 --roll-step 9" "--view perspective --center 70,62 --radius 54 --sphere-radius $R --distance 0.3" "$SPOTS"
no_worse persp-off ortho-off
# A real environment: the image RMSE alone (no spots of known direction).
studio="$top_srcdir/data/hdri/studio.exr"
run studio-o "--env $studio --sphere-radius $R" "--sphere-radius $R" "--env $studio"
run studio-p "--env $studio --view perspective --sphere-radius $R --distance 0.35 --roll 40" \
    "--view perspective --sphere-radius $R --distance 0.35" "--env $studio"
no_worse studio-p studio-o
exit $fail
