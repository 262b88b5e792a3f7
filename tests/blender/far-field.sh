#!/bin/sh
# far-field.sh — the far-field bake's numerics (the add-on's far_field.py,
# numpy only) against closed forms (tests/blender/far_field.py); no Blender.
: "${top_srcdir:?}"
py="${PYTHON3_SYSTEM:-/usr/bin/python3}"
"$py" -c 'import numpy' 2>/dev/null || { echo "SKIP: $py has no numpy"; exit 77; }
PYTHONDONTWRITEBYTECODE=1 "$py" "$top_srcdir/tests/blender/far_field.py" "$top_srcdir/tools/blender/probeseq_blender"
