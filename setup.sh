#!/bin/sh
# setup.sh — install what is missing (Debian packages through apt-get), build
# probeseq, then run one job:  ./setup.sh demo   or   ./setup.sh check
# Without an argument it only builds. Safe to run again: it installs nothing
# that is present and rebuilds only what changed.
set -eu
cd "$(dirname "$0")"

job=${1:-build}
case $job in build|demo|check|distcheck) ;; *)
  echo "usage: ./setup.sh [build|demo|check|distcheck]" >&2; exit 2 ;;
esac

# Build tools, libraries, and the external programs the tests compare against
# (blender: the add-on's tests render with Cycles, headless).
packages="build-essential autoconf automake libtool autoconf-archive pkg-config
  clang libclang-rt-14-dev
  libzstd-dev libxxhash-dev libopenexr-dev openexr libimath-dev
  libopenvdb-dev libopenvdb-tools python3-openvdb libboost-dev libtbb-dev
  libopenimageio-dev openimageio-tools python3-openimageio
  libjansson-dev libcairo2-dev libcmocka-dev
  libsqlite3-dev libssl-dev
  libceres-dev libeigen3-dev
  slurm-wlm slurm-client munge
  blender"

missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "setup: installing$missing"
  sudo=""; [ "$(id -u)" = 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq $missing
fi

jobs=$(nproc 2>/dev/null || echo 2)
[ -x configure ] && [ configure -nt configure.ac ] || autoreconf -fi
[ -f Makefile ] || ./configure
make -j"$jobs"

case $job in
  build) ;;
  demo) ./tools/demo.sh ;;
  check) make -j"$jobs" check ;;
  distcheck) make -j"$jobs" distcheck ;;
esac
