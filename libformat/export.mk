# libformat/export.mk: libpseq-export, the exporters and converters beside
# libpseq (which keeps only zstd and xxhash): OpenEXR through its C core,
# OpenVDB in one C++ file behind a C header, and the conversions of
# `pseq convert`. Not installed; linked into the pseq tool.
noinst_LTLIBRARIES += libpseq-export.la
libpseq_export_la_SOURCES = \
	libformat/pseq_exr.h \
	libformat/exr_writer.c
libpseq_export_la_CFLAGS = $(AM_CFLAGS) $(OPENEXR_CFLAGS)
libpseq_export_la_CXXFLAGS = $(AM_CXXFLAGS)
libpseq_export_la_LIBADD = $(OPENEXR_CORE_LIBS) $(PTHREAD_LIBS) -lm
