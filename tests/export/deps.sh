#!/bin/sh
# The architecture of issue 3: libpseq links only zstd and xxhash (and the C
# library); the pseq tool does not link OpenVDB, whose module pseq-vdb.so is
# loaded on the first VDB written; without the module, export vdb fails
# with one line naming the output, and nothing else is affected.
. "$top_srcdir/tests/cli/lib.sh"
command -v objdump >/dev/null || { echo "objdump missing"; exit 77; }
lib="$top_builddir/.libs/libpseq.so"
if [ -f "$lib" ]; then
  objdump -p "$lib" | awk '/NEEDED/ {print $2}' > needed
  # (the sanitizer runtimes come with --enable-sanitizers)
  grep -v -E '^(libzstd|libxxhash|libm|libc|libasan|libubsan)\.so' needed > extra
  [ -s extra ] && fail "libpseq.so needs more than zstd and xxhash: $(tr '\n' ' ' < extra)"
  grep -q '^libzstd' needed && grep -q '^libxxhash' needed || fail "libpseq.so: NEEDED $(tr '\n' ' ' < needed)"
fi
objdump -p "$PSEQ" | awk '/NEEDED/ {print $2}' > needed
grep -E 'openvdb|tbb|OpenImageIO|boost' needed > heavy && fail "pseq links $(tr '\n' ' ' < heavy) at start-up"

# A copy of the tool away from the build tree, with no module to find.
"$top_builddir/tests/export/make-fixture" f.pseq --probes 4 --size 16x8 --volume --no-probes || exit 99
cp "$PSEQ" ./pseq-alone
PSEQ_MODULE_DIR="$work/none"; export PSEQ_MODULE_DIR
run ./pseq-alone export vdb f.pseq -o x.vdb
if [ "$status" -eq 0 ] && [ -f x.vdb ]; then
  echo "an installed pseq-vdb.so was found: the missing-module case is not tested here"
else
  [ "$status" -eq 1 ] || fail "exit status $status without the module, expected 1"
  [ "$(wc -l < err)" -eq 1 ] || fail "stderr is not one line: $(cat err)"
  grep -q "^pseq export vdb: x.vdb: the module pseq-vdb.so could not be loaded" err || fail "stderr: $(cat err)"
  [ -e x.vdb ] && fail "x.vdb written"
fi
expect 0 ./pseq-alone --version
finish
