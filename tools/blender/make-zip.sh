#!/bin/sh
# make-zip.sh OUT.zip — the add-on as Blender installs it (Edit > Preferences
# > Add-ons > Install..., or bpy.ops.preferences.addon_install): a zip whose
# top folder is the package probeseq_blender/. `make blender-addon` runs it.
# OUT.zip appears only when complete.
set -eu
out=${1:?usage: make-zip.sh OUT.zip}
src=$(cd "$(dirname "$0")" && pwd)
dir=$(cd "$(dirname "$out")" && pwd)
tmp="$dir/$(basename "$out").tmp-$$"
trap 'rm -f "$tmp"' EXIT
(cd "$src" && python3 -c '
import pathlib, sys, zipfile
with zipfile.ZipFile(sys.argv[1], "w", zipfile.ZIP_DEFLATED) as z:
    for p in sorted(pathlib.Path("probeseq_blender").glob("*.py")):
        z.write(p)
' "$tmp")
mv "$tmp" "$dir/$(basename "$out")"
trap - EXIT
