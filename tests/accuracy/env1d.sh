#!/bin/sh
# env1d.sh — environment1D (render/pseq_env.h, reprojected) at points off the
# path against the brute-force fixture, for orthographic and perspective
# rigs imported and assembled from its mirror-ball sequences:
# - far field only (the analytic environment's spots): the lookup at a point
#   off the path must show each spot where it is, < 0.1 texel (the
#   single-viewpoint offset σ and the probe mapping both matter here);
# - with the near field (a lamp behind slats beside the path): against the
#   paper's method done ideally — each direction traced by the fixture from
#   the path point nearest its ray (Eq. 5) — the reprojected lookup must beat
#   the nearest probe, and perspective must be no worse than 1.2×
#   orthographic. The RMSE against the physical radiance at the point (what
#   the method itself cannot reach) is printed too, and the depth mode's
#   (spec/depth-proxy.md), which must be no worse than reprojected's (issue 18).
# shellcheck source=common.sh
. "${top_srcdir:?}/tests/accuracy/common.sh"
R=0.025
PATH_Z="--z0 -0.3 --z1 0.3"
POINTS="0.05,-0.03,0.0 -0.04,0.02,0.12"

# rig NAME FRAMES "RENDER-OPTIONS" "IMPORT-OPTIONS": a sequence, imported and assembled into $tmp/NAME-a.pseq.
rig() {
    mkdir -p "$tmp/$1"
    # shellcheck disable=SC2086
    "$FIXTURE" render "$tmp/$1" --frames "$2" $PATH_Z --supersample 2 $3 &&
        "$PSEQ" import "$tmp/$1.pseq" "$tmp/$1/ball_%04d.exr" --mapping mirror-ball \
            --tracking "$tmp/$1/track.csv" --pixel float $4 > /dev/null &&
        "$PSEQ" assemble "$tmp/$1.pseq" "$tmp/$1-a.pseq" --size 192x96 --pixel float -q --no-sync ||
        { echo "$1: the pipeline failed"; fail=1; return 1; }
    rm -rf "$tmp/$1" "$tmp/$1.pseq"
}
rmse() { "$FIXTURE" rmse "$1" "$2" | sed 's/relative RMSE //'; }

ORTHO="--sphere-radius $R"
PERSP="--view perspective --sphere-radius $R --distance 0.35"
for view in ortho persp; do
    eval "opts=\$$(echo "$view" | tr a-z A-Z)"
    # Far field: spots where they are, seen from off the path.
    # shellcheck disable=SC2154
    if rig "$view-far" 11 "$opts" "$opts"; then
        for p in $POINTS; do
            # shellcheck disable=SC2046
            "$FIXTURE" env1d "$tmp/$view-far-a.pseq" $(echo "$p" | tr , ' ') "$tmp/look.exr" || fail=1
            status=0
            "$FIXTURE" compare-env "$tmp/look.exr" --max-texels 0.1 > "$tmp/out" || status=1
            printf '%-6s far field at (%s): %s\n' "$view" "$p" "$(cat "$tmp/out")"
            [ $status -eq 0 ] || { echo "$view ($p): a spot is off by more than 0.1 texel"; fail=1; }
        done
    fi
    # Near field.
    rig "$view-near" 31 "--near $opts" "$opts" || continue
    for p in $POINTS; do
        at=$(echo "$p" | tr , ' ')
        [ -e "$tmp/ideal-$p.exr" ] ||
            # shellcheck disable=SC2086
            "$FIXTURE" truth-at $at "$tmp/ideal-$p.exr" --near --reproject $PATH_Z
        [ -e "$tmp/truth-$p.exr" ] || "$FIXTURE" truth-at $at "$tmp/truth-$p.exr" --near
        "$FIXTURE" env1d "$tmp/$view-near-a.pseq" $at "$tmp/rep.exr" --mode reprojected &&
            "$FIXTURE" env1d "$tmp/$view-near-a.pseq" $at "$tmp/near.exr" --mode nearest || fail=1
        rep=$(rmse "$tmp/rep.exr" "$tmp/ideal-$p.exr") nst=$(rmse "$tmp/near.exr" "$tmp/ideal-$p.exr")
        phys=$(rmse "$tmp/rep.exr" "$tmp/truth-$p.exr")
        "$FIXTURE" env1d "$tmp/$view-near-a.pseq" $at "$tmp/depth.exr" --mode depth || fail=1
        dphys=$(rmse "$tmp/depth.exr" "$tmp/truth-$p.exr")
        printf '%-6s near field at (%s): RMSE against the ideal method: reprojected %s, nearest %s; against the physical radiance %s (depth mode %s)\n' \
            "$view" "$p" "$rep" "$nst" "$phys" "$dphys"
        # the depth mode (spec/depth-proxy.md): no worse than reprojected, the issue's target.
        # Here the lamp lights no surface (no bars to fit: its cone is reprojected's, §2.4 step 6)
        # and rays stepping off a slat onto the sky are reprojected's (§3 step 2); README: 0.97-0.98x
        awk -v a="$dphys" -v b="$phys" 'BEGIN { exit !(a <= b) }' ||
            { echo "$view ($p): depth mode $dphys worse than reprojected $phys against the physical radiance"; fail=1; }
        echo "$view $p $rep" >> "$tmp/figures"
        awk -v a="$rep" -v b="$nst" 'BEGIN { exit !(a < b) }' ||
            { echo "$view ($p): reprojected no better than nearest"; fail=1; }
    done
done
# Perspective no worse than 1.2× orthographic, point by point.
for p in $POINTS; do
    o=$(awk -v p="$p" '$1 == "ortho" && $2 == p { print $3 }' "$tmp/figures")
    q=$(awk -v p="$p" '$1 == "persp" && $2 == p { print $3 }' "$tmp/figures")
    awk -v a="$q" -v b="$o" 'BEGIN { exit !(a != "" && b != "" && a <= 1.2 * b) }' ||
        { echo "($p): perspective RMSE ${q:-?} more than 1.2 times orthographic ${o:-?}"; fail=1; }
done
exit $fail
