#!/bin/sh
# env3d.sh — environment3D (render/pseq_env3d.h) on probe sets against the
# brute-force fixture's physical radiance (tests/accuracy/mirror_truth.h),
# next to environment1D reprojected with the same samples (issue 18):
# - outside the 1D assumption: two parallel passes 0.1 m apart in the plane
#   y = 0, the fixture's lamp 0.3 m above that plane behind its slats;
#   relative RMSE at points on, between and beside the passes, pooled over
#   the points as sqrt(mean of squares). The lightfield must beat 1D
#   reprojected over the two-pass 1D volume by ENV3D_MAX_RATIO: the issue's
#   target of 1/3 at 256 px and above (measured 0.23), 0.5 below;
# - inside it: one pass assembled as a probe set is the 1D case, and the
#   lookup must return environment1D's values (RMSE between them 0) and be
#   no worse against the truth.
# ENV3D_SIZE (mirror-ball pixels, default 256) sets the capture resolution:
# the error of both methods has a floor from it (at 128 px the ratio is
# 0.44: spec/environment3d.md §7; half the time).
# shellcheck source=common.sh
. "${top_srcdir:?}/tests/accuracy/common.sh"
R=0.025
SIZE=${ENV3D_SIZE:-256}
if [ "$SIZE" -ge 256 ]; then MAX_RATIO=${ENV3D_MAX_RATIO:-0.333}; else MAX_RATIO=${ENV3D_MAX_RATIO:-0.5}; fi
PATH_Z="--z0 -0.15 --z1 0.15"
POINTS="0.0,0.0,0.05 0.025,0.0,-0.05 0.05,0.0,0.0 0.075,0.0,0.05 0.1,0.0,-0.05"
assembly=$((SIZE * 3 / 2))x$((SIZE * 3 / 4))

# capture NAME "RENDER-OPTIONS": a sequence imported into $tmp/NAME.pseq and
# assembled both as the 1D volume (NAME-1d) and as a probe set (NAME-set).
capture() {
    mkdir -p "$tmp/$1"
    # shellcheck disable=SC2086
    "$FIXTURE" render "$tmp/$1" --size "${SIZE}x$SIZE" $PATH_Z --supersample 2 --sphere-radius $R --near $2 &&
        "$PSEQ" import "$tmp/$1.pseq" "$tmp/$1/ball_%04d.exr" --mapping mirror-ball \
            --tracking "$tmp/$1/track.csv" --pixel float --sphere-radius $R > /dev/null &&
        "$PSEQ" assemble "$tmp/$1.pseq" "$tmp/$1-1d.pseq" --size "$assembly" --pixel float -q --no-sync \
            2> "$tmp/$1-1d.err" &&
        "$PSEQ" assemble "$tmp/$1.pseq" "$tmp/$1-set.pseq" --size "$assembly" --pixel float -q --no-sync \
            --probe-set 2> "$tmp/$1-set.err" ||
        { echo "$1: the pipeline failed"; cat "$tmp/$1"-*.err; fail=1; return 1; }
    # pseq assemble warns about the path's shape for the 1D volume only
    [ -s "$tmp/$1-set.err" ] && { echo "$1: assemble --probe-set warned:"; cat "$tmp/$1-set.err"; fail=1; }
    rm -rf "${tmp:?}/$1" "$tmp/$1.pseq"
}
rmse() { "$FIXTURE" rmse "$1" "$2" | sed 's/relative RMSE //'; }

# Outside the 1D assumption: two passes.
if capture two "--frames 61 --passes 2 --pass-spacing 0.1"; then
    grep -q 'far from a line' "$tmp/two-1d.err" || { echo "two passes: no warning for the 1D volume"; fail=1; }
    for p in $POINTS; do
        at=$(echo "$p" | tr , ' ')
        # shellcheck disable=SC2086
        "$FIXTURE" truth-at $at "$tmp/truth.exr" --near &&
            "$FIXTURE" env1d "$tmp/two-1d.pseq" $at "$tmp/rep.exr" --mode reprojected &&
            "$FIXTURE" env1d "$tmp/two-1d.pseq" $at "$tmp/near.exr" --mode nearest &&
            "$FIXTURE" env3d "$tmp/two-set.pseq" $at "$tmp/lf.exr" || { fail=1; continue; }
        rep=$(rmse "$tmp/rep.exr" "$tmp/truth.exr") lf=$(rmse "$tmp/lf.exr" "$tmp/truth.exr")
        near=$(rmse "$tmp/near.exr" "$tmp/truth.exr")
        printf 'two passes at (%s): relative RMSE against the physical radiance: lightfield %s, 1D reprojected %s, nearest %s\n' \
            "$p" "$lf" "$rep" "$near"
        echo "$lf $rep $near" >> "$tmp/two"
    done
    awk -v max="$MAX_RATIO" -v size="$SIZE" '
        { lf += $1 * $1; rep += $2 * $2; near += $3 * $3; n++ }
        END {
            if (n < 5) { print "two passes: points missing"; exit 1 }
            lf = sqrt(lf / n); rep = sqrt(rep / n); near = sqrt(near / n); r = lf / rep
            printf "two passes, %d px, pooled over %d points: lightfield %.4f, 1D reprojected %.4f, nearest %.4f: ratio %.3f (issue target 0.333, test limit %s)\n", size, n, lf, rep, near, r, max
            exit !(r <= max)
        }' "$tmp/two" || { echo "two passes: lightfield not within $MAX_RATIO of 1D reprojected"; fail=1; }
fi

# Inside it: one pass, the probe set's lookup is environment1D's.
if capture one "--frames 31"; then
    for p in 0.0,0.0,0.05 0.02,0.0,-0.1; do
        at=$(echo "$p" | tr , ' ')
        # shellcheck disable=SC2086
        "$FIXTURE" truth-at $at "$tmp/truth.exr" --near &&
            "$FIXTURE" env1d "$tmp/one-1d.pseq" $at "$tmp/rep.exr" --mode reprojected &&
            "$FIXTURE" env3d "$tmp/one-set.pseq" $at "$tmp/lf.exr" || { fail=1; continue; }
        same=$(rmse "$tmp/lf.exr" "$tmp/rep.exr")
        rep=$(rmse "$tmp/rep.exr" "$tmp/truth.exr") lf=$(rmse "$tmp/lf.exr" "$tmp/truth.exr")
        printf 'one pass at (%s): lightfield %s, 1D reprojected %s, between them %s\n' "$p" "$lf" "$rep" "$same"
        awk -v a="$lf" -v b="$rep" -v s="$same" 'BEGIN { exit !(s == 0 && a <= b) }' ||
            { echo "one pass ($p): the probe set's lookup is not environment1D's"; fail=1; }
    done
fi
exit $fail
