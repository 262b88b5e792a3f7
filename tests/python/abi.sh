#!/bin/sh
# The package's ctypes and numpy mirrors of the C structs
# (tools/python/probeseq/_structs.py) have the sizes and field offsets the C
# compiler gives them (tests/python/abi-layout).
. "$top_srcdir/tests/python/common.sh"
"$top_builddir/tests/python/abi-layout" > c.txt || exit 99
$py - > py.txt <<'PY' || fail "listing the package's layouts"
import ctypes
from probeseq import _structs as S
for name, t in S.C_NAMES.items():
    print(name, ctypes.sizeof(t))
    for f in t._fields_:
        print(f"{name}.{f[0]}", getattr(t, f[0]).offset)
for name, dt in S.C_DTYPES.items():
    print(name, dt.itemsize)
    for f in dt.names:
        print(f"{name}.{f}", dt.fields[f][1])
PY
diff -u c.txt py.txt >&2 || fail "the package's struct layouts differ from C's"
[ "$(wc -l < c.txt)" -gt 150 ] || fail "too few fields compared: $(wc -l < c.txt)"
finish
