# libformat/export.mk: libpseq-export, the exporters and converters beside
# libpseq (which keeps only zstd and xxhash): OpenEXR through its C core,
# OpenVDB in one C++ file behind a C header, and the conversions of
# `pseq convert`. Not installed; linked into the pseq tool.
noinst_LTLIBRARIES += libpseq-export.la
libpseq_export_la_SOURCES = \
	libformat/pseq_exr.h \
	libformat/exr_writer.c \
	libformat/pseq_probes.h \
	libformat/probe_select.c \
	libformat/probe_remap.h \
	libformat/probe_remap.c \
	libformat/pseq_export.h \
	libformat/output_name.c \
	libformat/export_exr.c \
	libformat/z_resample.h \
	libformat/z_resample.c \
	libformat/volume_slices.h \
	libformat/volume_slices.c \
	libformat/volume_adaptive.h \
	libformat/volume_adaptive.c \
	libformat/pseq_convert.h \
	libformat/convert_internal.h \
	libformat/convert.c \
	libformat/convert_probe.c \
	libformat/convert_volume.c \
	libformat/pseq_sh.h \
	libformat/sh.c \
	libformat/pseq_lighting.h \
	libformat/lighting_quadrature.h \
	libformat/lighting_quadrature.c \
	libformat/lighting_volume.c \
	libformat/export_vdb.c \
	libformat/pseq_codec.h \
	libformat/wavelet_codec.c \
	libformat/pseq_vdb.h \
	libformat/vdb_module.h \
	libformat/vdb_module.c \
	libformat/module_load.h \
	libformat/module_load.c
libpseq_export_la_CPPFLAGS = $(AM_CPPFLAGS) -DPSEQ_MODULE_INSTALL_DIR='"$(pkglibdir)"'
libpseq_export_la_CFLAGS = $(AM_CFLAGS) $(OPENEXR_CFLAGS) $(ZSTD_CFLAGS)
libpseq_export_la_LIBADD = $(OPENEXR_CORE_LIBS) $(ZSTD_LIBS) $(PTHREAD_LIBS) -ldl -lm

# OpenVDB, loaded by vdb_module.c on the first VDB written: its libraries
# take ~60 ms to load, which every pseq command would pay if linked.
pkglib_LTLIBRARIES += libformat/pseq-vdb.la
libformat_pseq_vdb_la_SOURCES = libformat/vdb_writer.cc libformat/vdb_module.h libformat/pseq_vdb.h
# Default visibility: hidden copies of OpenVDB's template statics crash its
# initialize() (the grid registry); the module exports only its table anyway
# (everything else in vdb_writer.cc has internal linkage).
libformat_pseq_vdb_la_CXXFLAGS = $(AM_CXXFLAGS) $(IMATH_CFLAGS) $(TBB_CFLAGS)
libformat_pseq_vdb_la_LIBADD = $(OPENVDB_LIBS)
libformat_pseq_vdb_la_LDFLAGS = -module -avoid-version -shared -no-undefined

