# tests/accuracy.mk: accuracy against independent truth (issue 11). The
# fixture generator (tests/accuracy/mirror_truth.c) ray-traces mirror-ball
# rigs from first principles, without libpseq's geometry; the tests grade
# import, assembly, reprojection, calibration and the simulator's optics
# against it.
ACCURACY_FIXTURE = tests/accuracy/mirror_truth.c tests/accuracy/mirror_truth.h

check_PROGRAMS += tests/accuracy/mirror-fixture
tests_accuracy_mirror_fixture_SOURCES = tests/accuracy/mirror-fixture.c $(ACCURACY_FIXTURE)
tests_accuracy_mirror_fixture_CFLAGS = $(TESTCFLAGS) -I$(srcdir)/capture -I$(srcdir)/render
tests_accuracy_mirror_fixture_LDADD = $(RENDER_LIBS) $(CAPTURE_TEST_LIBS) $(PTHREAD_LIBS)
tests_accuracy_mirror_fixture_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_accuracy_mirror_fixture_SOURCES = tools/link-as-cxx.cc

TESTS += tests/accuracy/import-assemble.sh
EXTRA_DIST += tests/accuracy/import-assemble.sh tests/accuracy/common.sh

TESTS += tests/accuracy/calibrate-import.sh
EXTRA_DIST += tests/accuracy/calibrate-import.sh

TESTS += tests/accuracy/env1d.sh
EXTRA_DIST += tests/accuracy/env1d.sh

TESTS += tests/accuracy/env3d.sh
EXTRA_DIST += tests/accuracy/env3d.sh

# environment3D against the simulator's scene radiance (tests/files/lightfield-lamp.json)
check_PROGRAMS += tests/accuracy/sim-lookup
tests_accuracy_sim_lookup_SOURCES = tests/accuracy/sim-lookup.c
tests_accuracy_sim_lookup_CFLAGS = $(TESTCFLAGS) $(JANSSON_CFLAGS)
tests_accuracy_sim_lookup_LDADD = $(RENDER_LIBS) $(CAPTURE_TEST_LIBS) $(PTHREAD_LIBS)
tests_accuracy_sim_lookup_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_accuracy_sim_lookup_SOURCES = tools/link-as-cxx.cc
TESTS += tests/accuracy/sim-lightfield.sh
EXTRA_DIST += tests/accuracy/sim-lightfield.sh tests/files/lightfield-lamp.json

check_PROGRAMS += tests/accuracy/test-sim-optics
TESTS += tests/accuracy/test-sim-optics
tests_accuracy_test_sim_optics_SOURCES = tests/accuracy/test-sim-optics.c $(ACCURACY_FIXTURE)
tests_accuracy_test_sim_optics_CFLAGS = $(TESTCFLAGS) -I$(srcdir)/capture
tests_accuracy_test_sim_optics_LDADD = $(CAPTURE_TEST_LIBS)
tests_accuracy_test_sim_optics_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_accuracy_test_sim_optics_SOURCES = tools/link-as-cxx.cc
