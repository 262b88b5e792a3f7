#!/bin/sh
# `make install DESTDIR=...` puts the package where /usr/bin/python3 looks
# under the prefix, with the libraries it loads (libpseq in libdir, the
# module pseq-python in pkglibdir), and the installed package
# imports (from DESTDIR: PYTHONPATH and PROBESEQ_LIBRARY_PATH point into it)
# and reads a container.
. "$top_srcdir/tests/python/common.sh"
dest="$work/dest"
make -s -C "$top_builddir" DESTDIR="$dest" install-libLTLIBRARIES install-pkglibLTLIBRARIES \
  install-dist_probeseqDATA install-nodist_probeseqDATA install-pkgincludeHEADERS >make.log 2>&1 || { cat make.log >&2; fail "make install"; finish; }
eval "$(make -s -C "$top_builddir" --no-print-directory print-python-dirs)"
[ -f "$dest$probeseqdir/__init__.py" ] || fail "no package in $probeseqdir"
[ -f "$dest$probeseqdir/_install.py" ] || fail "no _install.py"
grep -q "\"$libdir\"" "$dest$probeseqdir/_install.py" || fail "_install.py does not name $libdir"
[ -f "$dest$libdir/libpseq.so.1" ] || fail "libpseq.so.1 not installed"
[ -f "$dest$pkglibdir/pseq-python.so" ] || fail "pseq-python.so not installed in $pkglibdir"
# the lookups' module carries libpseq-render inside it: that library and its
# convenience libraries are never installed, and the module exports only
# environment1D's calls
for f in "$dest$libdir"/libpseq-render* "$dest$libdir"/libpseq-util* "$dest$pkglibdir"/pseq-python-codec*; do
  [ ! -e "$f" ] || fail "$f installed"
done
exported=$(nm -D --defined-only "$dest$pkglibdir/pseq-python.so" | awk '$2 == "T" { print $3 }' | grep -v '^pseq_env' | grep -v '^pseq_environment1d')
[ -z "$exported" ] || fail "pseq-python.so exports more than environment1D: $exported"
# Debian's python3 searches the folder the package went to (unless installed elsewhere on purpose)
case "$probeseqdir" in
  */dist-packages/*|*/site-packages/*)
    $py -c "import sys; sys.exit('$(dirname "$probeseqdir")' not in sys.path)" ||
      echo "note: $(dirname "$probeseqdir") is not on $py's sys.path (prefix $prefix)" ;;
esac
PYTHONPATH="$dest$(dirname "$probeseqdir")" PROBESEQ_LIBRARY_PATH="$dest$libdir:$dest$pkglibdir" \
  $py -c "
import probeseq, sys
assert probeseq.__file__.startswith('$dest'), probeseq.__file__
with probeseq.open('$files/good-every-kind.pseq') as f:
    v = f.volume()
    print(probeseq.__version__, v, probeseq.env1d(v, 'nearest')([0, 0, 0], [0, 1, 0]))
" || fail "the installed package"
finish
