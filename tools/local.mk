# tools/: the pseq front end, one subcommand per file (commands.h lists
# them). Argument parsing and printing only: the work is in the libraries.
bin_PROGRAMS += pseq
pseq_SOURCES = \
	tools/pseq.c \
	tools/commands.h \
	tools/cli.c \
	tools/cli.h \
	tools/cli_options.c \
	tools/signals.h \
	tools/signals.c \
	tools/cmd_info.c \
	tools/cmd_verify.c \
	tools/cmd_recover.c \
	tools/cmd_plan.c \
	tools/cmd_capture.h \
	tools/cmd_capture.c \
	tools/cmd_capture_simulate.c \
	tools/cmd_capture_record.c \
	tools/metadata.h \
	tools/metadata.c \
	tools/cmd_import.c \
	tools/cmd_assemble.c \
	tools/cmd_calibrate.c \
	tools/cmd_track.c \
	tools/range.h \
	tools/range.c \
	tools/cmd_export.h \
	tools/cmd_export.c \
	tools/cmd_export_exr.c \
	tools/cmd_export_vdb.c \
	tools/cmd_export_lights.c \
	tools/cmd_convert.c \
	tools/light_tables.h \
	tools/light_tables.c \
	tools/cmd_render.c \
	tools/image_sheet.h \
	tools/image_sheet.c \
	tools/fig_common.h \
	tools/fig_common.c \
	tools/cmd_fig9.c \
	tools/cmd_fig7.c \
	tools/cmd_archive.c \
	tools/cmd_farm.c \
	tools/farm_jobs.h \
	tools/farm_jobs.c
pseq_CFLAGS = $(AM_CFLAGS) $(JANSSON_CFLAGS) $(CAIRO_CFLAGS)
pseq_LDADD = $(FARM_LIBS) $(RENDER_LIBS) $(EXPORT_LIBS) $(TRACK_LIBS) $(CAPTURE_LIBS) $(ARCHIVE_LIBS) $(IMAGEIO_LIBS) $(UTIL_LIBS) libpseq.la $(JANSSON_LIBS) $(PTHREAD_LIBS) -lm
# Link libpseq statically into the tool so the build tree needs no wrapper.
pseq_LDFLAGS = $(AM_LDFLAGS) -static
# Area libraries hold C++ (OpenImageIO, OpenVDB shims): link with the C++ driver.
nodist_EXTRA_pseq_SOURCES = tools/link-as-cxx.cc

# The Blender add-on (a zip of Python files; its tests are tests/blender.mk).
include tools/blender/blender.mk
