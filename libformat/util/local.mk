# libformat/util/: helpers every library shares, one copy each, never
# installed: module loading, the parallel-for, the random-number mixer and
# generators, vector maths, messages, the JSON field readers.
noinst_LTLIBRARIES += libpseq-util.la
libpseq_util_la_SOURCES = \
	libformat/util/vecmath.h \
	libformat/util/rng.h \
	libformat/util/message.h \
	libformat/util/utc_time.h \
	libformat/util/module_load.h \
	libformat/util/module_load.c \
	libformat/util/parallel.h \
	libformat/util/parallel.c \
	libformat/util/json_fields.h \
	libformat/util/json_fields.c
libpseq_util_la_CFLAGS = $(AM_CFLAGS) $(JANSSON_CFLAGS)
libpseq_util_la_LIBADD = $(JANSSON_LIBS) $(PTHREAD_LIBS) -ldl
UTIL_LIBS = libpseq-util.la $(JANSSON_LIBS) $(PTHREAD_LIBS) -ldl
