# libformat/: libpseq, the container library (spec/format.md). Depends only
# on zstd and xxhash. Symbols are hidden unless marked PSEQ_EXPORT.
lib_LTLIBRARIES += libpseq.la
libpseq_la_SOURCES = \
	libformat/internal.h \
	libformat/error.c \
	libformat/context.c \
	libformat/hash.h \
	libformat/hash.c \
	libformat/hash_avx2.c \
	libformat/file_digest.c \
	libformat/layout.c \
	libformat/index.c \
	libformat/writer.c \
	libformat/encoded.c \
	libformat/temp_registry.c \
	libformat/reader.c \
	libformat/mapfile.c \
	libformat/walk.c \
	libformat/verify.c \
	libformat/verify_sphere_view.h \
	libformat/verify_sphere_view.c \
	libformat/recover.c \
	libformat/rec_layout.c \
	libformat/rec_kv.c \
	libformat/rec_camera.c \
	libformat/rec_calibration.c \
	libformat/rec_raw_frame.c \
	libformat/rec_tracking.c \
	libformat/rec_tracking_uncertainty.c \
	libformat/rec_probe.c \
	libformat/rec_probe_set.c \
	libformat/rec_gap.c \
	libformat/rec_volume_coded.c \
	libformat/rec_light_tables.c \
	libformat/rec_any.c \
	libformat/rec_values.c \
	libformat/pixel.c \
	libformat/mapping_geometry.h \
	libformat/mapping.c \
	libformat/solid_angle.c \
	libformat/sphere_view.c \
	libformat/image.c \
	libformat/output_file.c \
	libformat/wavelet_codec.c
libpseq_la_CPPFLAGS = $(AM_CPPFLAGS) -DPSEQ_BUILDING_LIBRARY
libpseq_la_CFLAGS = $(AM_CFLAGS) -fvisibility=hidden $(ZSTD_CFLAGS) $(XXHASH_CFLAGS)
libpseq_la_LIBADD = $(ZSTD_LIBS) $(XXHASH_LIBS) -lm
# current:revision:age — bump per libtool's rules when the ABI changes.
libpseq_la_LDFLAGS = -version-info $(PSEQ_LT_VERSION) -no-undefined

# Public headers: libformat/include/pseq/ holds them and nothing else.
pkginclude_HEADERS += \
	libformat/include/pseq/pseq.h \
	libformat/include/pseq/pseq_temp.h \
	libformat/include/pseq/pseq_records.h \
	libformat/include/pseq/pseq_mapping.h \
	libformat/include/pseq/pseq_image.h \
	libformat/include/pseq/pseq_pixel.h \
	libformat/include/pseq/pseq_output.h \
	libformat/include/pseq/pseq_codec.h

# The folders below libformat/ each build a library of their own:
# util (never installed helpers), imageio (images through OpenImageIO),
# export (OpenEXR, OpenVDB, convert), archive (the SQLite catalog),
# farm (Slurm job arrays for `pseq farm`).
include libformat/util/local.mk
include libformat/imageio/local.mk
include libformat/export/local.mk
include libformat/archive/local.mk
include libformat/farm/local.mk
