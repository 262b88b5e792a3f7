# tools/export.mk: the commands of the export and conversion area (their
# library is libformat/export.mk). Included at the end of tools/local.mk,
# after pseq_SOURCES is set.
pseq_SOURCES += \
	tools/range.h \
	tools/range.c \
	tools/cmd_export.h \
	tools/cmd_export.c \
	tools/cmd_export_exr.c \
	tools/cmd_export_vdb.c \
	tools/cmd_export_lights.c \
	tools/cmd_convert.c \
	tools/export_lookup.h \
	tools/export_lookup.c
