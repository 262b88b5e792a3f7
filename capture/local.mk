# capture/: sensor and timing model, simulator, recorder, importers, assembly
# and calibration. Library: libpseq-capture (not installed).
noinst_LTLIBRARIES += libpseq-capture.la
libpseq_capture_la_SOURCES = \
	capture/image_io.h \
	capture/image_io.cc
libpseq_capture_la_CFLAGS = $(AM_CFLAGS)
libpseq_capture_la_CXXFLAGS = $(AM_CXXFLAGS) $(OIIO_CFLAGS)
libpseq_capture_la_LIBADD = $(OIIO_LIBS)
CAPTURE_LIBS = libpseq-capture.la $(OIIO_LIBS)
include capture/io.mk
