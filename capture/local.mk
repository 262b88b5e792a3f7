# capture/: sensor and timing model, simulator, recorder, importers, assembly
# and calibration. Library: libpseq-capture (not installed).
noinst_LTLIBRARIES += libpseq-capture.la
libpseq_capture_la_SOURCES = \
	capture/image_io.h \
	capture/image_io.c
libpseq_capture_la_CPPFLAGS = $(AM_CPPFLAGS) -DPSEQ_MODULE_INSTALL_DIR='"$(pkglibdir)"'
libpseq_capture_la_CFLAGS = $(AM_CFLAGS)
CAPTURE_LIBS = libpseq-capture.la

# OpenImageIO, loaded by image_io.c on first use (see image_io.h).
pkglib_LTLIBRARIES += capture/pseq-oiio.la
capture_pseq_oiio_la_SOURCES = capture/image_io_oiio.cc capture/image_io.h
capture_pseq_oiio_la_CXXFLAGS = $(AM_CXXFLAGS) $(OIIO_CFLAGS) -fvisibility=hidden
capture_pseq_oiio_la_LIBADD = $(OIIO_LIBS)
capture_pseq_oiio_la_LDFLAGS = -module -avoid-version -shared -no-undefined
include capture/io.mk
