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
	libformat/layout.c \
	libformat/index.c \
	libformat/writer.c \
	libformat/pseq_temp.h \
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
	libformat/rec_probe.c \
	libformat/rec_gap.c \
	libformat/rec_volume_coded.c \
	libformat/rec_any.c \
	libformat/rec_values.c \
	libformat/pixel.c \
	libformat/geometry.h \
	libformat/mapping.c \
	libformat/solid_angle.c \
	libformat/sphere_view.c \
	libformat/image.c \
	libformat/pseq_output.h \
	libformat/output_file.c
libpseq_la_CPPFLAGS = $(AM_CPPFLAGS) -DPSEQ_BUILDING_LIBRARY
libpseq_la_CFLAGS = $(AM_CFLAGS) -fvisibility=hidden $(ZSTD_CFLAGS) $(XXHASH_CFLAGS)
libpseq_la_LIBADD = $(ZSTD_LIBS) $(XXHASH_LIBS) -lm
# current:revision:age — bump per libtool's rules when the ABI changes.
libpseq_la_LDFLAGS = -version-info $(PSEQ_LT_VERSION) -no-undefined

pkginclude_HEADERS += \
	libformat/pseq.h \
	libformat/pseq_temp.h \
	libformat/pseq_records.h \
	libformat/pseq_mapping.h \
	libformat/pseq_image.h \
	libformat/pseq_pixel.h \
	libformat/pseq_math.h

# The exporters (OpenEXR, OpenVDB) live in their own library beside libpseq.
include libformat/export.mk
EXPORT_LIBS = libpseq-export.la $(OPENEXR_CORE_LIBS) $(ZSTD_LIBS) -ldl

# Slurm job arrays for `pseq farm`.
include libformat/farm/local.mk
