#!/bin/sh
# calibrate-import.sh — `pseq calibrate sphere` on imported photographs: the
# brute-force fixture renders a ball off-centre and not inscribed, in a
# calibration target (a checker all round, so the outline has texture to
# end at), orthographic and perspective; it is imported with the default
# (inscribed) guess and with wrong ones, and the calibration must find the
# true centre and radius within 0.1 px orthographic. In perspective the view
# just past the limb is not one direction but a cone of them, which the
# estimator's smooth-background model only approximates: it is biased there
# (0.45 px on this case, the same from every start), so the limit is 0.6 px
# until the estimator models perspective backgrounds. Then the calibrated file is assembled
# and graded against the environment like any import (import-assemble.sh).
# shellcheck source=common.sh
. "${top_srcdir:?}/tests/accuracy/common.sh"

# case NAME CX CY R TOLERANCE "VIEW-OPTIONS" GUESSES...: each guess "X,Y RADIUS" or "default".
case_() {
    name=$1 cx=$2 cy=$3 r=$4 tol=$5 view=$6
    shift 6
    mkdir -p "$tmp/$name"
    # shellcheck disable=SC2086
    "$FIXTURE" render "$tmp/$name" --env target --size 160x120 --center "$cx,$cy" --radius "$r" --frames 3 $view ||
        { echo "$name: render failed"; fail=1; return; }
    for guess in "$@"; do
        set --
        [ "$guess" = default ] || set -- --center "${guess% *}" --radius "${guess#* }"
        # shellcheck disable=SC2086
        if ! "$PSEQ" import "$tmp/$name.pseq" "$tmp/$name/ball_%04d.exr" --mapping mirror-ball \
                --tracking "$tmp/$name/track.csv" --force $view "$@" > /dev/null ||
            ! "$PSEQ" calibrate sphere "$tmp/$name.pseq" > "$tmp/out" 2> "$tmp/err"; then
            echo "$name, guess $guess: $(cat "$tmp/err")"
            fail=1
            continue
        fi
        # "camera 0: centre (86.288, 57.642) radius 47.206 px (was ...": the estimate against the truth.
        line=$(head -1 "$tmp/out")
        echo "$name (truth $cx,$cy r $r), guess $guess: $line"
        echo "$line" | awk -v cx="$cx" -v cy="$cy" -v r="$r" -v tol="$tol" '{
            gsub(/[(),]/, " "); x = $4; y = $5; rr = $7
            e = x - cx; if (e < 0) e = -e; f = y - cy; if (f < 0) f = -f; g = rr - r; if (g < 0) g = -g
            printf "  error: centre %.3f, %.3f px, radius %.3f px\n", e, f, g
            exit !(e < tol && f < tol && g < tol) }' || { echo "  beyond $tol px"; fail=1; }
    done
    # The calibrated import assembles like a correctly guessed one.
    "$PSEQ" assemble "$tmp/$name.pseq" "$tmp/$name-a.pseq" --size 192x96 --pixel float -q --no-sync &&
        "$PSEQ" export exr "$tmp/$name-a.pseq" --volume -o "$tmp/$name/out.%04d.exr" --float > /dev/null ||
        { echo "$name: assembling the calibrated file failed"; fail=1; }
    rm -rf "$tmp/$name" "$tmp/$name.pseq" "$tmp/$name-a.pseq"
}

case_ ortho 86.3 57.6 47.2 0.1 "--sphere-radius 0.025" default "82,60 43" "90,55 50"
case_ persp 75.4 62.1 51.7 0.6 "--view perspective --sphere-radius 0.025 --distance 0.3" default "79,58 48"
exit $fail
