# tests/capture.mk: tests of capture/ (sensor model, pseq plan, scene,
# optics, simulator, pseq capture simulate). Unit tests link the capture
# library, which holds C++ (OpenImageIO): link them with the C++ driver.
CAPTURE_TESTLIBS = $(CAPTURE_LIBS) $(TESTLIBS) $(PTHREAD_LIBS)
CAPTURE_TESTCFLAGS = $(TESTCFLAGS) $(JANSSON_CFLAGS)

check_PROGRAMS += tests/capture/test-sim-freeform
TESTS += tests/capture/test-sim-freeform
tests_capture_test_sim_freeform_SOURCES = tests/capture/test-sim-freeform.c
nodist_EXTRA_tests_capture_test_sim_freeform_SOURCES = tools/link-as-cxx.cc
tests_capture_test_sim_freeform_CFLAGS = $(CAPTURE_TESTCFLAGS)
tests_capture_test_sim_freeform_LDADD = $(CAPTURE_TESTLIBS)
tests_capture_test_sim_freeform_LDFLAGS = $(TESTLDFLAGS)

check_PROGRAMS += tests/capture/test-sensor
tests_capture_test_sensor_SOURCES = tests/capture/test-sensor.c
nodist_EXTRA_tests_capture_test_sensor_SOURCES = tools/link-as-cxx.cc
tests_capture_test_sensor_CFLAGS = $(CAPTURE_TESTCFLAGS)
tests_capture_test_sensor_LDADD = $(CAPTURE_TESTLIBS)
tests_capture_test_sensor_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/capture/test-sensor

check_PROGRAMS += tests/capture/test-optics
tests_capture_test_optics_SOURCES = tests/capture/test-optics.c
nodist_EXTRA_tests_capture_test_optics_SOURCES = tools/link-as-cxx.cc
tests_capture_test_optics_CFLAGS = $(CAPTURE_TESTCFLAGS)
tests_capture_test_optics_LDADD = $(CAPTURE_TESTLIBS)
tests_capture_test_optics_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/capture/test-optics

check_PROGRAMS += tests/capture/test-scene
tests_capture_test_scene_SOURCES = tests/capture/test-scene.c
nodist_EXTRA_tests_capture_test_scene_SOURCES = tools/link-as-cxx.cc
tests_capture_test_scene_CFLAGS = $(CAPTURE_TESTCFLAGS)
tests_capture_test_scene_LDADD = $(CAPTURE_TESTLIBS)
tests_capture_test_scene_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/capture/test-scene

check_PROGRAMS += tests/capture/test-simulate
tests_capture_test_simulate_SOURCES = tests/capture/test-simulate.c
nodist_EXTRA_tests_capture_test_simulate_SOURCES = tools/link-as-cxx.cc
tests_capture_test_simulate_CFLAGS = $(CAPTURE_TESTCFLAGS)
tests_capture_test_simulate_LDADD = $(CAPTURE_TESTLIBS)
tests_capture_test_simulate_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/capture/test-simulate

# CLI tests (they get $PSEQ, $top_srcdir, $PYTHON3_SYSTEM).
TESTS += tests/capture/plan.sh tests/capture/simulate.sh
EXTRA_DIST += tests/capture/plan.sh tests/capture/simulate.sh tests/capture/records.py
