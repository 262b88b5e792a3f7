# tests/render.mk: tests of render/ (environment1D, sampling, the renderer)
# and of the render commands.
RENDER_TEST_LIBS = $(RENDER_LIBS) $(TESTLIBS) $(PTHREAD_LIBS)
check_PROGRAMS += tests/render/test-env1d
TESTS += tests/render/test-env1d
noinst_HEADERS += tests/render/synth.h

tests_render_test_env1d_SOURCES = tests/render/test-env1d.c tests/render/synth.c
tests_render_test_env1d_CFLAGS = $(TESTCFLAGS)
tests_render_test_env1d_LDADD = $(RENDER_TEST_LIBS)
tests_render_test_env1d_LDFLAGS = $(TESTLDFLAGS) -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc

check_PROGRAMS += tests/render/test-env3d
TESTS += tests/render/test-env3d
tests_render_test_env3d_SOURCES = tests/render/test-env3d.c tests/render/synth.c
tests_render_test_env3d_CFLAGS = $(TESTCFLAGS)
tests_render_test_env3d_LDADD = $(RENDER_TEST_LIBS)
tests_render_test_env3d_LDFLAGS = $(TESTLDFLAGS)
check_PROGRAMS += tests/render/test-env-depth
TESTS += tests/render/test-env-depth
tests_render_test_env_depth_SOURCES = tests/render/test-env-depth.c tests/render/synth.c
tests_render_test_env_depth_CFLAGS = $(TESTCFLAGS)
tests_render_test_env_depth_LDADD = $(RENDER_TEST_LIBS)
tests_render_test_env_depth_LDFLAGS = $(TESTLDFLAGS)

check_PROGRAMS += tests/render/test-env-batch
TESTS += tests/render/test-env-batch
tests_render_test_env_batch_SOURCES = tests/render/test-env-batch.c tests/render/synth.c
tests_render_test_env_batch_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/render
tests_render_test_env_batch_CFLAGS = $(TESTCFLAGS)
tests_render_test_env_batch_LDADD = $(RENDER_TEST_LIBS)
tests_render_test_env_batch_LDFLAGS = $(TESTLDFLAGS)

check_PROGRAMS += tests/render/test-env-position
TESTS += tests/render/test-env-position
tests_render_test_env_position_SOURCES = tests/render/test-env-position.c
tests_render_test_env_position_CFLAGS = $(TESTCFLAGS)
tests_render_test_env_position_LDADD = $(RENDER_TEST_LIBS)
tests_render_test_env_position_LDFLAGS = $(TESTLDFLAGS)

check_PROGRAMS += tests/render/test-sampling
TESTS += tests/render/test-sampling
tests_render_test_sampling_SOURCES = tests/render/test-sampling.c tests/render/synth.c
tests_render_test_sampling_CFLAGS = $(TESTCFLAGS)
tests_render_test_sampling_LDADD = $(RENDER_TEST_LIBS)
tests_render_test_sampling_LDFLAGS = $(TESTLDFLAGS)

check_PROGRAMS += tests/render/test-light-tables
TESTS += tests/render/test-light-tables
tests_render_test_light_tables_SOURCES = tests/render/test-light-tables.c tests/render/synth.c
tests_render_test_light_tables_CFLAGS = $(TESTCFLAGS)
tests_render_test_light_tables_LDADD = $(RENDER_TEST_LIBS)
tests_render_test_light_tables_LDFLAGS = $(TESTLDFLAGS)

check_PROGRAMS += tests/render/test-render
TESTS += tests/render/test-render
tests_render_test_render_SOURCES = tests/render/test-render.c
tests_render_test_render_CFLAGS = $(TESTCFLAGS)
tests_render_test_render_LDADD = $(RENDER_TEST_LIBS)
tests_render_test_render_LDFLAGS = $(TESTLDFLAGS)

# the renderer's deferred, batched light lookups against direct ones, bit for bit
check_PROGRAMS += tests/render/test-lookup-queue
TESTS += tests/render/test-lookup-queue
tests_render_test_lookup_queue_SOURCES = tests/render/test-lookup-queue.c tests/render/stage_scene.c tests/render/stage_scene.h
tests_render_test_lookup_queue_CFLAGS = $(TESTCFLAGS)
tests_render_test_lookup_queue_LDADD = $(RENDER_TEST_LIBS)
tests_render_test_lookup_queue_LDFLAGS = $(TESTLDFLAGS)

# the CLI: tests/render/make-volume writes the synthetic volumes it renders
check_PROGRAMS += tests/render/make-volume
tests_render_make_volume_SOURCES = tests/render/make-volume.c tests/render/synth.c
tests_render_make_volume_CFLAGS = $(TESTCFLAGS)
tests_render_make_volume_LDADD = $(TESTLIBS)
tests_render_make_volume_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/render/render-cli.sh
EXTRA_DIST += tests/render/render-cli.sh
TESTS += tests/render/light-tables-cli.sh
EXTRA_DIST += tests/render/light-tables-cli.sh
TESTS += tests/render/render-lightfield.sh
EXTRA_DIST += tests/render/render-lightfield.sh
check_PROGRAMS += tests/render/image-equal
tests_render_image_equal_SOURCES = tests/render/image-equal.c
tests_render_image_equal_CFLAGS = $(TESTCFLAGS)
tests_render_image_equal_LDADD = $(CAPTURE_LIBS) $(TESTLIBS)
tests_render_image_equal_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_render_image_equal_SOURCES = tools/link-as-cxx.cc
TESTS += tests/render/figures.sh
EXTRA_DIST += tests/render/figures.sh

# make bench: lookups/s (against environment() and OpenImageIO), whole renders, memory.
BENCHMARKS += tests/bench/bench-env1d
EXTRA_PROGRAMS += tests/bench/bench-env1d
tests_bench_bench_env1d_SOURCES = tests/bench/bench-env1d.cc tests/render/synth.c
tests_bench_bench_env1d_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/tests/render
tests_bench_bench_env1d_CFLAGS = $(AM_CFLAGS)
tests_bench_bench_env1d_CXXFLAGS = $(AM_CXXFLAGS) $(OIIO_CFLAGS) $(IMATH_CFLAGS)
tests_bench_bench_env1d_LDADD = $(RENDER_LIBS) libpseq.la $(OIIO_LIBS) $(PTHREAD_LIBS) -lm
tests_bench_bench_env1d_LDFLAGS = $(AM_LDFLAGS) -static
BENCHMARKS += tests/bench/bench-env3d
EXTRA_PROGRAMS += tests/bench/bench-env3d
tests_bench_bench_env3d_SOURCES = tests/bench/bench-env3d.c tests/render/synth.c
tests_bench_bench_env3d_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/tests/render
tests_bench_bench_env3d_CFLAGS = $(AM_CFLAGS)
tests_bench_bench_env3d_LDADD = $(RENDER_LIBS) libpseq.la $(PTHREAD_LIBS) -lm
tests_bench_bench_env3d_LDFLAGS = $(AM_LDFLAGS) -static
BENCHMARKS += tests/bench/bench-env-depth
EXTRA_PROGRAMS += tests/bench/bench-env-depth
tests_bench_bench_env_depth_SOURCES = tests/bench/bench-env-depth.c tests/render/synth.c
tests_bench_bench_env_depth_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/tests/render
tests_bench_bench_env_depth_CFLAGS = $(AM_CFLAGS)
tests_bench_bench_env_depth_LDADD = $(RENDER_LIBS) libpseq.la $(PTHREAD_LIBS) -lm
tests_bench_bench_env_depth_LDFLAGS = $(AM_LDFLAGS) -static
BENCHMARKS += tests/bench/bench-render
EXTRA_PROGRAMS += tests/bench/bench-render
tests_bench_bench_render_SOURCES = tests/bench/bench-render.c tests/render/synth.c tests/render/stage_scene.c tests/render/stage_scene.h
tests_bench_bench_render_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/tests/render
tests_bench_bench_render_CFLAGS = $(AM_CFLAGS)
tests_bench_bench_render_LDADD = $(RENDER_LIBS) libpseq.la $(PTHREAD_LIBS) -lm
tests_bench_bench_render_LDFLAGS = $(AM_LDFLAGS) -static

# Pre-flight limits of every command with a size option (issue 12 item 4);
# its fixtures come from the assemble, export and render helpers.
TESTS += tests/cli/limits.sh
EXTRA_DIST += tests/cli/limits.sh
BENCHMARKS += tests/bench/bench-noise
EXTRA_PROGRAMS += tests/bench/bench-noise
tests_bench_bench_noise_SOURCES = tests/bench/bench-noise.c tests/render/synth.c
tests_bench_bench_noise_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/tests/render -DPSEQ_SRCDIR='"$(abs_top_srcdir)"'
tests_bench_bench_noise_CFLAGS = $(AM_CFLAGS)
tests_bench_bench_noise_LDADD = $(RENDER_LIBS) libpseq.la $(PTHREAD_LIBS) -lm
tests_bench_bench_noise_LDFLAGS = $(AM_LDFLAGS) -static
# The sphere's noise by pseq and by Blender's Cycles in one run (issue 14):
# `make bench-noise-cycles` (needs blender and ./setup.sh demo's volume).
dist_noinst_SCRIPTS += tests/bench/bench-noise-cycles.sh
EXTRA_DIST += tests/blender/noise_sphere.py
bench-noise-cycles: tests/bench/bench-noise pseq$(EXEEXT)
	$(top_srcdir)/tests/bench/bench-noise-cycles.sh
.PHONY: bench-noise-cycles
