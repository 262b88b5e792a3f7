# tests/fault.mk: a full or failing disk under every command that writes
# (issue 12). tests/fault/fault.c is an LD_PRELOAD library, built only for
# make check; tests/fault/full-disk.sh runs the commands under it.
check_LTLIBRARIES = tests/fault/pseq-fault.la
tests_fault_pseq_fault_la_SOURCES = tests/fault/fault.c
tests_fault_pseq_fault_la_CFLAGS = -std=c11 -D_GNU_SOURCE $(PSEQ_WARN_CFLAGS)
tests_fault_pseq_fault_la_LIBADD = -ldl
# -rpath makes libtool build a shared object rather than a convenience archive.
tests_fault_pseq_fault_la_LDFLAGS = -module -avoid-version -shared -no-undefined -rpath /nowhere
TESTS += tests/fault/full-disk.sh
EXTRA_DIST += tests/fault/full-disk.sh
