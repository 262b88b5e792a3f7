# common.sh — sourced by tests/blender/*.sh: skip (77) without Blender,
# a temporary folder, the add-on zip built from the tree, Blender kept out
# of the user's own configuration, and the helpers the tests share.
: "${PSEQ:?}" "${top_srcdir:?}" "${top_builddir:?}"
command -v "${BLENDER:-blender}" >/dev/null 2>&1 || { echo "SKIP: blender is not installed (setup.sh installs it)"; exit 77; }
BLENDER=$(command -v "${BLENDER:-blender}")
py="${PYTHON3_SYSTEM:-/usr/bin/python3}"
here="$top_srcdir/tests/blender"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/pseq-blender.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
# addon_install writes into the user's scripts folder: make it the test's
BLENDER_USER_SCRIPTS="$tmp/blender-scripts"; export BLENDER_USER_SCRIPTS
BLENDER_USER_CONFIG="$tmp/blender-config"; export BLENDER_USER_CONFIG
"$top_srcdir/tools/blender/make-zip.sh" "$tmp/probeseq_blender.zip" || { echo "FAIL: make-zip.sh"; exit 1; }
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# blender_render OUTPREFIX SCENE.json ARGS...: blender_scene.py's Cycles frames
blender_render() {
  out=$1 scene=$2; shift 2
  "$BLENDER" -b --factory-startup --python "$here/blender_scene.py" -- --addon "$tmp/probeseq_blender.zip" \
    --scene "$scene" --out "$out" "$@" > "$out.log" 2>&1 || { cat "$out.log"; return 1; }
  grep -q "Error\|Traceback" "$out.log" && { cat "$out.log"; return 1; }
  return 0
}
# rmse TEST.exr REF.exr: "relative-RMSE mean-ratio pixels" (compare.py, OpenImageIO)
rmse() { "$py" "$here/compare.py" "$1" "$2"; }
# seconds START END: END − START of two `date +%s.%N` readings
seconds() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }
# below A B: is A < B (decimals)?
below() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a < b) }'; }
