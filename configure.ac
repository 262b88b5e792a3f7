# probeseq: spatially varying image based lighting from light probe sequences.
AC_PREREQ([2.69])
AC_INIT([probeseq], [0.1.0], [], [probeseq])
AC_CONFIG_AUX_DIR([build-aux])
AC_CONFIG_MACRO_DIR([m4])
AC_CONFIG_SRCDIR([libformat/include/pseq/pseq.h])
AC_CONFIG_HEADERS([config.h])
AM_INIT_AUTOMAKE([1.16 foreign subdir-objects silent-rules color-tests parallel-tests tar-pax -Wall])
AM_SILENT_RULES([yes])
AM_PROG_AR
LT_INIT
AC_PROG_CC
AC_PROG_CXX
AC_C_BIGENDIAN([AC_MSG_ERROR([probeseq needs a little-endian host: records are mapped in place (spec/format.md, section 1)])])

# libtool -version-info current:revision:age for libpseq; see libformat/local.mk.
AC_SUBST([PSEQ_LT_VERSION], [1:0:0])

m4_define([pseq_need_pkg], [PKG_CHECK_MODULES([$1], [$2], [],
  [AC_MSG_ERROR([$2 not found: install the Debian package $3 (apt-get install $3)])])])

pseq_need_pkg([ZSTD], [libzstd >= 1.4.0], [libzstd-dev])
pseq_need_pkg([XXHASH], [libxxhash >= 0.8.0], [libxxhash-dev])
pseq_need_pkg([OPENEXR], [OpenEXR >= 3.1], [libopenexr-dev])
pseq_need_pkg([IMATH], [Imath >= 3.1], [libimath-dev])
pseq_need_pkg([OIIO], [OpenImageIO >= 2.2], [libopenimageio-dev])
pseq_need_pkg([JANSSON], [jansson >= 2.10], [libjansson-dev])
pseq_need_pkg([CAIRO], [cairo >= 1.14], [libcairo2-dev])
pseq_need_pkg([CMOCKA], [cmocka >= 1.1], [libcmocka-dev])
pseq_need_pkg([TBB], [tbb], [libtbb-dev])
# The archive (libformat/archive/): its catalog and its fixity digests.
pseq_need_pkg([SQLITE3], [sqlite3 >= 3.31], [libsqlite3-dev])
pseq_need_pkg([LIBCRYPTO], [libcrypto >= 1.1], [libssl-dev])

# The exporters use only OpenEXR's C core (libOpenEXRCore, "C all the way").
pseq_save_LIBS=$LIBS
AC_SEARCH_LIBS([exr_start_write], [OpenEXRCore OpenEXRCore-3_1], [],
  [AC_MSG_ERROR([OpenEXR's C core (libOpenEXRCore) not found: install the Debian package libopenexr-dev])])
LIBS=$pseq_save_LIBS
AS_CASE([$ac_cv_search_exr_start_write], ["none required"], [OPENEXR_CORE_LIBS=""],
  [OPENEXR_CORE_LIBS=$ac_cv_search_exr_start_write])
AC_SUBST([OPENEXR_CORE_LIBS])

AX_PTHREAD([], [AC_MSG_ERROR([POSIX threads are required (libc6-dev)])])
AC_SEARCH_LIBS([sqrt], [m])

# OpenVDB ships no pkg-config file on Debian: check by a link test.
AC_LANG_PUSH([C++])
AC_CHECK_HEADER([boost/version.hpp], [],
  [AC_MSG_ERROR([Boost headers not found: install the Debian package libboost-dev])])
pseq_save_LIBS=$LIBS
pseq_save_CXXFLAGS=$CXXFLAGS
LIBS="-lopenvdb $TBB_LIBS $IMATH_LIBS $LIBS"
CXXFLAGS="$CXXFLAGS $IMATH_CFLAGS $TBB_CFLAGS"
AC_MSG_CHECKING([for OpenVDB])
AC_LINK_IFELSE([AC_LANG_PROGRAM([[#include <openvdb/openvdb.h>]], [[openvdb::initialize();]])],
  [AC_MSG_RESULT([yes])],
  [AC_MSG_RESULT([no])
   AC_MSG_ERROR([OpenVDB not found: install the Debian packages libopenvdb-dev libboost-dev libtbb-dev])])
LIBS=$pseq_save_LIBS
CXXFLAGS=$pseq_save_CXXFLAGS
AC_LANG_POP([C++])
AC_SUBST([OPENVDB_LIBS], ["-lopenvdb $TBB_LIBS $IMATH_LIBS"])

# Ceres Solver (with Eigen) for `pseq track`'s bundle adjustment (capture/track_solver.cc):
# optional. Debian's libceres-dev ships no pkg-config file: check by a link test.
# Without it everything else builds and `pseq track` says what to install.
AC_ARG_WITH([ceres], [AS_HELP_STRING([--without-ceres], [build without Ceres Solver (pseq track then refuses)])],
  [], [with_ceres=check])
pseq_have_eigen=no
AS_IF([test "x$with_ceres" != xno],
  [PKG_CHECK_MODULES([EIGEN3], [eigen3 >= 3.3], [pseq_have_eigen=yes], [pseq_have_eigen=no])])
pseq_have_ceres=no
AS_IF([test "x$pseq_have_eigen" = xyes], [
  AC_LANG_PUSH([C++])
  pseq_save_LIBS=$LIBS
  pseq_save_CXXFLAGS=$CXXFLAGS
  LIBS="-lceres -lglog $LIBS"
  CXXFLAGS="$CXXFLAGS $EIGEN3_CFLAGS"
  AC_MSG_CHECKING([for Ceres Solver])
  AC_LINK_IFELSE([AC_LANG_PROGRAM([[#include <ceres/ceres.h>]], [[ceres::Problem problem;]])],
    [pseq_have_ceres=yes])
  AC_MSG_RESULT([$pseq_have_ceres])
  LIBS=$pseq_save_LIBS
  CXXFLAGS=$pseq_save_CXXFLAGS
  AC_LANG_POP([C++])])
AS_IF([test "x$pseq_have_ceres" = xyes],
  [AC_DEFINE([HAVE_CERES], [1], [Ceres Solver is available: pseq track works])
   AC_SUBST([CERES_CFLAGS], ["$EIGEN3_CFLAGS"])
   AC_SUBST([CERES_LIBS], ["-lceres -lglog"])],
  [AS_IF([test "x$with_ceres" = xyes], [AC_MSG_ERROR([--with-ceres: Ceres Solver not found (apt-get install libceres-dev)])])
   AC_MSG_WARN([building without Ceres Solver: pseq track will be unavailable (apt-get install libceres-dev)])])
AM_CONDITIONAL([HAVE_CERES], [test "x$pseq_have_ceres" = xyes])

# Switches.
AC_ARG_ENABLE([werror], [AS_HELP_STRING([--enable-werror], [treat compiler warnings as errors])])
AC_ARG_ENABLE([sanitizers], [AS_HELP_STRING([--enable-sanitizers], [build with AddressSanitizer and UndefinedBehaviorSanitizer])])
AC_ARG_ENABLE([fuzzing], [AS_HELP_STRING([--enable-fuzzing], [build libFuzzer targets (needs CC=clang CXX=clang++)])])

PSEQ_WARN_CFLAGS="-Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Wno-unused-parameter"
PSEQ_WARN_CXXFLAGS="-Wall -Wextra -Wno-unused-parameter"
AS_IF([test "x$enable_werror" = xyes], [
  PSEQ_WARN_CFLAGS="$PSEQ_WARN_CFLAGS -Werror"
  PSEQ_WARN_CXXFLAGS="$PSEQ_WARN_CXXFLAGS -Werror"])
AC_SUBST([PSEQ_WARN_CFLAGS])
AC_SUBST([PSEQ_WARN_CXXFLAGS])

PSEQ_SAN_FLAGS=""
AS_IF([test "x$enable_sanitizers" = xyes],
  [PSEQ_SAN_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"])
AC_SUBST([PSEQ_SAN_FLAGS])

AM_CONDITIONAL([FUZZING], [test "x$enable_fuzzing" = xyes])
AS_IF([test "x$enable_fuzzing" = xyes], [
  AS_CASE([$CC], [*clang*], [], [AC_MSG_ERROR([--enable-fuzzing needs clang: ./configure CC=clang CXX=clang++ --enable-fuzzing])])
  # Coverage instrumentation everywhere, so libFuzzer sees inside the libraries;
  # only the fuzz targets link libFuzzer's main (tests/local.mk).
  PSEQ_SAN_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"])

AC_PATH_PROG([PYTHON3_SYSTEM], [python3], [], [/usr/bin])
# Where `make install` puts the Python package (tools/python/): the first
# directory under $prefix on Debian's /usr/bin/python3's sys.path
# (${prefix}/lib/python3.X/dist-packages for /usr/local, .../python3/dist-packages
# for /usr), so that it imports without PYTHONPATH; --with-python-dir=DIR to choose.
AC_ARG_WITH([python-dir], [AS_HELP_STRING([--with-python-dir=DIR], [install the Python package probeseq in DIR])],
  [PSEQ_PYTHON_DIR=$withval], [
  pseq_prefix=$prefix; test "x$pseq_prefix" = xNONE && pseq_prefix=$ac_default_prefix
  pseq_site=`$PYTHON3_SYSTEM -c "import sys
p = sys.argv[[1]].rstrip('/')
print(next((d[[len(p):]] for d in sys.path if d.startswith(p + '/') and d.endswith('-packages')), ''))" "$pseq_prefix" 2>/dev/null`
  AS_IF([test -n "$pseq_site"], [PSEQ_PYTHON_DIR="\${prefix}$pseq_site"],
    [PSEQ_PYTHON_DIR="\${prefix}/lib/python3/dist-packages"
     AC_MSG_WARN([$PYTHON3_SYSTEM searches no directory under $pseq_prefix: the Python package will need PYTHONPATH=$pseq_prefix/lib/python3/dist-packages])])])
AC_SUBST([PSEQ_PYTHON_DIR])
AC_CONFIG_FILES([Makefile pseq.pc])
AC_OUTPUT
