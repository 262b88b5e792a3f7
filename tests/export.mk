# tests/export.mk: tests of export and conversion (libpseq-export, pseq
# export, pseq convert). The fixture writer builds containers whose content
# is known in closed form (tests/export/fixture.h).
EXPORT_TEST_LIBS = libpseq-export.la $(OPENEXR_CORE_LIBS) $(OPENVDB_LIBS) $(TESTLIBS) $(PTHREAD_LIBS)

check_PROGRAMS += tests/export/make-fixture
tests_export_make_fixture_SOURCES = tests/export/make-fixture.c tests/export/fixture.c tests/export/fixture.h
tests_export_make_fixture_CFLAGS = $(TESTCFLAGS)
tests_export_make_fixture_LDADD = $(TESTLIBS)
tests_export_make_fixture_LDFLAGS = $(TESTLDFLAGS)
