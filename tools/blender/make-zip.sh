#!/bin/sh
# make-zip.sh OUT.zip — the add-on as Blender installs it (Edit > Preferences
# > Add-ons > Install..., or bpy.ops.preferences.addon_install): a zip whose
# top folder is the package probeseq_blender/. `make blender-addon` runs it.
set -eu
out=${1:?usage: make-zip.sh OUT.zip}
src=$(cd "$(dirname "$0")" && pwd)
tmp="$out.tmp-$$"
trap 'rm -f "$tmp"' EXIT
(cd "$src" && python3 -c '
import sys, zipfile, pathlib
with zipfile.ZipFile(sys.argv[1], "w", zipfile.ZIP_DEFLATED) as z:
    for p in sorted(pathlib.Path("probeseq_blender").glob("*.py")):
        z.write(p)
' "$(cd "$(dirname "$tmp")" && pwd)/$(basename "$tmp")")
mv "$tmp" "$out"
trap - EXIT
