# env.sh — sourced where a test runs /usr/bin/python3 on the package: the
# paths that make `import probeseq` use the source tree's package over the
# build tree's libraries, and the ASan runtime a sanitizer build needs.
PYTHONPATH="$top_srcdir/tools/python"
PROBESEQ_LIBRARY_PATH="$top_builddir/.libs:$top_builddir/tools/python/.libs"
PYTHONDONTWRITEBYTECODE=1 # the source tree stays as it was (make distcheck)
export PYTHONPATH PROBESEQ_LIBRARY_PATH PYTHONDONTWRITEBYTECODE
# Libraries built with --enable-sanitizers need the ASan runtime loaded
# first; Python's own allocations are not ours to leak-check.
if objdump -p "$top_builddir/.libs/libpseq.so" 2>/dev/null | grep -q 'NEEDED.*libasan'; then
  LD_PRELOAD=$(${CC:-gcc} -print-file-name=libasan.so)
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
  export LD_PRELOAD ASAN_OPTIONS
fi
