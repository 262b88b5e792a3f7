# libformat/imageio/: reading and writing images (EXR, PNG, TIFF, HDR, …)
# through OpenImageIO, for every tool. OpenImageIO lives in a module loaded
# on first use (image_io.h says why), so this library links only libdl.
noinst_LTLIBRARIES += libpseq-imageio.la
libpseq_imageio_la_SOURCES = \
	libformat/imageio/image_io.h \
	libformat/imageio/image_io.c \
	libformat/imageio/oiio_module.h
libpseq_imageio_la_CPPFLAGS = $(AM_CPPFLAGS) -DPSEQ_MODULE_INSTALL_DIR='"$(pkglibdir)"'
libpseq_imageio_la_LIBADD = -ldl
IMAGEIO_LIBS = libpseq-imageio.la $(UTIL_LIBS)

pkglib_LTLIBRARIES += libformat/imageio/pseq-oiio.la
libformat_imageio_pseq_oiio_la_SOURCES = libformat/imageio/image_io_oiio.cc libformat/imageio/oiio_module.h libformat/imageio/image_io.h
libformat_imageio_pseq_oiio_la_CXXFLAGS = $(AM_CXXFLAGS) $(OIIO_CFLAGS) -fvisibility=hidden
libformat_imageio_pseq_oiio_la_LIBADD = $(OIIO_LIBS)
libformat_imageio_pseq_oiio_la_LDFLAGS = -module -avoid-version -shared -no-undefined
