# tests/render.mk: tests of render/ (environment1D, sampling, the renderer)
# and of the render commands.
RENDER_TEST_LIBS = libpseq-render.la $(TESTLIBS) $(PTHREAD_LIBS)
RENDER_UNIT_TESTS = \
	tests/render/test-env1d
check_PROGRAMS += $(RENDER_UNIT_TESTS)
TESTS += $(RENDER_UNIT_TESTS)
noinst_HEADERS += tests/render/synth.h

tests_render_test_env1d_SOURCES = tests/render/test-env1d.c tests/render/synth.c
tests_render_test_env1d_CFLAGS = $(TESTCFLAGS)
tests_render_test_env1d_LDADD = $(RENDER_TEST_LIBS)
tests_render_test_env1d_LDFLAGS = $(TESTLDFLAGS) -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc

RENDER_UNIT_TESTS += tests/render/test-sampling
check_PROGRAMS += tests/render/test-sampling
TESTS += tests/render/test-sampling
tests_render_test_sampling_SOURCES = tests/render/test-sampling.c tests/render/synth.c
tests_render_test_sampling_CFLAGS = $(TESTCFLAGS)
tests_render_test_sampling_LDADD = $(RENDER_TEST_LIBS)
tests_render_test_sampling_LDFLAGS = $(TESTLDFLAGS)

RENDER_UNIT_TESTS += tests/render/test-render
check_PROGRAMS += tests/render/test-render
TESTS += tests/render/test-render
tests_render_test_render_SOURCES = tests/render/test-render.c
tests_render_test_render_CFLAGS = $(TESTCFLAGS)
tests_render_test_render_LDADD = $(RENDER_TEST_LIBS)
tests_render_test_render_LDFLAGS = $(TESTLDFLAGS)
