# probeseq: one non-recursive Makefile; each folder keeps its part in local.mk.
ACLOCAL_AMFLAGS = -I m4
AM_CPPFLAGS = -I$(top_srcdir)/libformat -I$(top_srcdir)/capture -I$(top_srcdir)/render -I$(top_srcdir)/libformat/archive -I$(top_builddir)
AM_CFLAGS = -std=c11 -D_GNU_SOURCE $(PSEQ_WARN_CFLAGS) $(PSEQ_SAN_FLAGS) $(PTHREAD_CFLAGS)
AM_CXXFLAGS = -std=c++17 $(PSEQ_WARN_CXXFLAGS) $(PSEQ_SAN_FLAGS) $(PTHREAD_CFLAGS)
AM_LDFLAGS = $(PSEQ_SAN_FLAGS)

lib_LTLIBRARIES =
pkglib_LTLIBRARIES =
noinst_LTLIBRARIES =
bin_PROGRAMS =
noinst_PROGRAMS =
check_PROGRAMS =
check_SCRIPTS =
TESTS =
EXTRA_DIST =
CLEANFILES =
dist_man_MANS = tools/pseq.1
pkginclude_HEADERS =
noinst_HEADERS =
dist_noinst_SCRIPTS =
dist_noinst_DATA =

# Public headers install as <pseq/pseq.h> (pseq.pc adds -I$(includedir)/pseq).
pkgincludedir = $(includedir)/pseq

pkgconfigdir = $(libdir)/pkgconfig
pkgconfig_DATA = pseq.pc

# Tests see the built tools and the source tree; they write only below their own
# temporary folder so that `make distcheck` passes (read-only srcdir).
AM_TESTS_ENVIRONMENT = \
	PSEQ='$(abs_top_builddir)/pseq'; export PSEQ; \
	top_srcdir='$(abs_top_srcdir)'; export top_srcdir; \
	top_builddir='$(abs_top_builddir)'; export top_builddir; \
	PSEQ_MODULE_DIR='$(abs_top_builddir)/capture/.libs'; export PSEQ_MODULE_DIR; \
	PYTHON3_SYSTEM='$(PYTHON3_SYSTEM)'; export PYTHON3_SYSTEM; \
	LSAN_OPTIONS='suppressions=$(abs_top_srcdir)/tests/lsan.supp'; export LSAN_OPTIONS;
TEST_EXTENSIONS = .sh
SH_LOG_COMPILER = $(SHELL)

# Each area's local.mk sets the libraries it links into the pseq tool:
# RENDER_LIBS, EXPORT_LIBS (libformat/local.mk), CAPTURE_LIBS; tools/local.mk
# links them in that order, before libpseq.

include libformat/local.mk
include libformat/archive/local.mk
include tools/local.mk
include capture/local.mk
include render/local.mk
include tests/local.mk

EXTRA_DIST += README.md spec setup.sh .ci/run data tools/demo.sh
