# libformat/export/: libpseq-export, the exporters and converters beside
# libpseq (which keeps only zstd and xxhash): OpenEXR through its C core,
# OpenVDB in one C++ file behind a C header, and the conversions of
# `pseq convert`. Not installed; linked into the pseq tool.
noinst_LTLIBRARIES += libpseq-export.la
libpseq_export_la_SOURCES = \
	libformat/export/pseq_exr.h \
	libformat/export/exr_writer.c \
	libformat/export/pseq_probes.h \
	libformat/export/probe_select.c \
	libformat/export/probe_remap.h \
	libformat/export/probe_remap.c \
	libformat/export/pseq_export.h \
	libformat/export/output_name.c \
	libformat/export/export_exr.c \
	libformat/export/z_resample.h \
	libformat/export/z_resample.c \
	libformat/export/volume_slices.h \
	libformat/export/volume_slices.c \
	libformat/export/volume_adaptive.h \
	libformat/export/volume_adaptive.c \
	libformat/export/pseq_convert.h \
	libformat/export/convert_internal.h \
	libformat/export/convert.c \
	libformat/export/convert_probe.c \
	libformat/export/convert_volume.c \
	libformat/export/pseq_sh.h \
	libformat/export/sh.c \
	libformat/export/pseq_lighting_grid.h \
	libformat/export/lighting_grid.c \
	libformat/export/export_vdb.c \
	libformat/export/pseq_vdb.h \
	libformat/export/vdb_module.h \
	libformat/export/vdb_module.c
libpseq_export_la_CPPFLAGS = $(AM_CPPFLAGS) -DPSEQ_MODULE_INSTALL_DIR='"$(pkglibdir)"'
libpseq_export_la_CFLAGS = $(AM_CFLAGS) $(OPENEXR_CFLAGS) $(ZSTD_CFLAGS)
libpseq_export_la_LIBADD = $(OPENEXR_CORE_LIBS) $(ZSTD_LIBS) $(PTHREAD_LIBS) -ldl -lm
EXPORT_LIBS = libpseq-export.la $(OPENEXR_CORE_LIBS) $(ZSTD_LIBS) $(UTIL_LIBS)

# OpenVDB, loaded by vdb_module.c on the first VDB written: its libraries
# take ~60 ms to load, which every pseq command would pay if linked.
pkglib_LTLIBRARIES += libformat/export/pseq-vdb.la
libformat_export_pseq_vdb_la_SOURCES = libformat/export/vdb_writer.cc libformat/export/vdb_module.h libformat/export/pseq_vdb.h
# Default visibility: hidden copies of OpenVDB's template statics crash its
# initialize() (the grid registry); the module exports only its table anyway
# (everything else in vdb_writer.cc has internal linkage).
libformat_export_pseq_vdb_la_CXXFLAGS = $(AM_CXXFLAGS) $(IMATH_CFLAGS) $(TBB_CFLAGS)
libformat_export_pseq_vdb_la_LIBADD = $(OPENVDB_LIBS)
libformat_export_pseq_vdb_la_LDFLAGS = -module -avoid-version -shared -no-undefined

