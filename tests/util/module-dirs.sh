#!/bin/sh
# module-dirs.sh — the one module loader (libformat/util/module_load.h) as
# the tool uses it: both modules found in a build tree at their places
# (libformat/imageio/.libs, libformat/export/.libs) with no PSEQ_MODULE_DIR;
# PSEQ_MODULE_DIR as a ':'-separated list, empty and missing entries
# skipped; a module whose table is not the one this build expects (here
# pseq-vdb.so under the OIIO module's name) refused with one line and
# passed over for the next folder.
. "$top_srcdir/tests/cli/lib.sh"
export PSEQ_QUIET=1
imageio="$top_builddir/libformat/imageio/.libs"
export_dir="$top_builddir/libformat/export/.libs"
cp "$top_srcdir/tests/capture-io/data/studio-256x128.exr" ll_0000.exr || exit 99
"$top_builddir/tests/export/make-fixture" f.pseq --probes 4 --size 16x8 --volume --no-probes || exit 99

# image_io (the OIIO module) and the VDB writer, each a module.
use_both() { # TOOL: import an image, export a VDB
  rm -f i.pseq x.vdb
  run env "$@" import i.pseq ll_%04d.exr --mapping latlong
  [ "$status" -eq 0 ] || fail "$*: import exited $status: $(cat err)"
  run env "$@" export vdb f.pseq -o x.vdb
  [ "$status" -eq 0 ] && [ -s x.vdb ] || fail "$*: export vdb exited $status: $(cat err)"
}

# 1. The build tree, found from the running program.
use_both -u PSEQ_MODULE_DIR "$PSEQ"

# 2. A copy away from the build tree: only the list finds them.
cp "$PSEQ" ./pseq-alone
use_both PSEQ_MODULE_DIR="$work/none::$export_dir:$imageio:" ./pseq-alone

# 3. A stale module first in the list is refused, the next one used.
mkdir stale
ln -s "$export_dir/pseq-vdb.so" stale/pseq-oiio.so
run env PSEQ_MODULE_DIR="$work/stale:$imageio" ./pseq-alone import i2.pseq ll_%04d.exr --mapping latlong
[ "$status" -eq 0 ] || fail "stale then good: import exited $status: $(cat err)"
run env PSEQ_MODULE_DIR="$work/stale" ./pseq-alone import i3.pseq ll_%04d.exr --mapping latlong
if [ "$status" -eq 0 ]; then
  echo "an installed pseq-oiio.so was found: the refused-module case is not tested here"
else
  [ "$status" -eq 1 ] || fail "stale only: exit status $status, expected 1"
  [ "$(wc -l < err)" -eq 1 ] || fail "stale only: stderr is not one line: $(cat err)"
  grep_err "the module pseq-oiio.so could not be loaded (looked in $work/stale"
  grep_err "$work/stale/pseq-oiio.so: no pseq_oiio_module_ops (built for another version)"
  [ -e i3.pseq ] && fail "stale only: i3.pseq written"
fi
finish
