# tests/track.mk: `pseq track` (capture/track*, spec/tracking.md): the solver
# against bearings computed in the test from known poses and points, the
# association on blobs made in the test from lights and a path it chooses,
# and the command on simulated sessions against the simulator's true
# tracking.
check_PROGRAMS += tests/track/test-track-solver
tests_track_test_track_solver_SOURCES = tests/track/test-track-solver.c
nodist_EXTRA_tests_track_test_track_solver_SOURCES = tools/link-as-cxx.cc
tests_track_test_track_solver_CFLAGS = $(TESTCFLAGS)
tests_track_test_track_solver_LDADD = $(TRACK_LIBS) $(CAPTURE_LIBS) $(TESTLIBS) $(PTHREAD_LIBS)
tests_track_test_track_solver_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/track/test-track-solver

# the association on blobs the test makes from lights and a path it chooses
check_PROGRAMS += tests/track/test-track-associate
tests_track_test_track_associate_SOURCES = tests/track/test-track-associate.c
nodist_EXTRA_tests_track_test_track_associate_SOURCES = tools/link-as-cxx.cc
tests_track_test_track_associate_CFLAGS = $(TESTCFLAGS)
tests_track_test_track_associate_LDADD = $(TRACK_LIBS) $(CAPTURE_LIBS) $(TESTLIBS) $(PTHREAD_LIBS)
tests_track_test_track_associate_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/track/test-track-associate

TESTS += tests/track/track.sh tests/track/track-freeform.sh tests/track/track-twopass.sh
EXTRA_DIST += tests/track/lib.sh tests/track/track.sh tests/track/track-freeform.sh tests/track/track-twopass.sh tests/track/track_errors.py tests/track/render_diff.py tests/track/lamps-scene.json
