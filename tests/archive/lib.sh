# lib.sh — what the archive tests share (sourced after tests/cli/lib.sh, in
# the test's own folder): small containers with a known lineage, and the
# independent catalog check.
#   sim.pseq  a simulated raw capture        asm.pseq  assembled from sim.pseq
#   conv.pseq converted from asm.pseq         lund.pseq, kiruna.pseq  imported probes
#             (16x8)                                    with place and date
PSEQ_DATA_DIR="$top_srcdir/data"; export PSEQ_DATA_DIR
PSEQ_QUIET=1; export PSEQ_QUIET
PY=${PYTHON3_SYSTEM:-/usr/bin/python3}
check_catalog="$top_srcdir/tests/archive/check_catalog.py"

# make_sessions [lineage] [places]: the containers above (default both).
make_sessions() {
  want=${*:-lineage places}
  case $want in *lineage*)
    "$PSEQ" capture simulate -q --size 32 --frames 3 --supersample 1 --truth none sim.pseq || exit 99
    "$PSEQ" assemble sim.pseq asm.pseq > /dev/null 2>&1 || exit 99
    "$PSEQ" convert asm.pseq conv.pseq --size 16x8 > /dev/null 2>&1 || exit 99 ;;
  esac
  case $want in *places*)
    oiiotool --pattern constant:color=1,0.5,0.25 32x16 3 -d half -o probe.exr || exit 99
    "$PSEQ" import lund.pseq probe.exr --mapping latlong --session place=Lund --session date=2024-05-01 \
      --session rig=handheld > /dev/null || exit 99
    "$PSEQ" import kiruna.pseq probe.exr --mapping latlong --session place=Kiruna --session date=2025-02-11 \
      --session rig=rail > /dev/null || exit 99 ;;
  esac
}

# make_probes N FILE...: containers of N, N+1, ... probes (tests/export/make-fixture), distinct bytes
make_probes() {
  n=$1; shift
  for f in "$@"; do
    "$top_builddir/tests/export/make-fixture" "$f" --probes "$n" --size 32x16 || exit 99
    n=$((n + 1))
  done
}

# sha FILE: its SHA-256 by coreutils
sha() { sha256sum "$1" | cut -c1-64; }
# id_of FILE: the archive id it must get (12 hex digits of its SHA-256)
id_of() { sha256sum "$1" | cut -c1-12; }
