# tests/geometry.mk: tests of the mappings and mirror-sphere geometry
# (libformat/mapping.c, solid_angle.c, sphere_view.c, image.c).
GEOMETRY_TESTS = \
	tests/geometry/test-mapping \
	tests/geometry/test-sphere-view \
	tests/geometry/test-image
check_PROGRAMS += $(GEOMETRY_TESTS)
TESTS += $(GEOMETRY_TESTS)
noinst_HEADERS += tests/geometry/geom_test.h

tests_geometry_test_mapping_SOURCES = tests/geometry/test-mapping.c
tests_geometry_test_mapping_CFLAGS = $(TESTCFLAGS)
tests_geometry_test_mapping_LDADD = $(TESTLIBS)
tests_geometry_test_mapping_LDFLAGS = $(TESTLDFLAGS)

tests_geometry_test_sphere_view_SOURCES = tests/geometry/test-sphere-view.c
tests_geometry_test_sphere_view_CFLAGS = $(TESTCFLAGS)
tests_geometry_test_sphere_view_LDADD = $(TESTLIBS)
tests_geometry_test_sphere_view_LDFLAGS = $(TESTLDFLAGS)

tests_geometry_test_image_SOURCES = tests/geometry/test-image.c
tests_geometry_test_image_CFLAGS = $(TESTCFLAGS)
tests_geometry_test_image_LDADD = $(TESTLIBS)
tests_geometry_test_image_LDFLAGS = $(TESTLDFLAGS)

# make bench: lookups per second against a plain (u,v) bilinear baseline.
BENCHMARKS += tests/bench/bench-sample
EXTRA_PROGRAMS += tests/bench/bench-sample
tests_bench_bench_sample_SOURCES = tests/bench/bench-sample.c
tests_bench_bench_sample_CFLAGS = $(AM_CFLAGS)
tests_bench_bench_sample_LDADD = libpseq.la -lm
tests_bench_bench_sample_LDFLAGS = $(AM_LDFLAGS) -static
