# tools/: the pseq front end, one subcommand per file (commands.h lists them).
bin_PROGRAMS += pseq
# Areas add their subcommands with `pseq_SOURCES += tools/cmd_....c` in their own local.mk.
pseq_SOURCES = \
	tools/pseq.c \
	tools/commands.h \
	tools/cli.c \
	tools/cli.h \
	tools/signals.h \
	tools/signals.c \
	tools/cmd_info.c \
	tools/cmd_verify.c \
	tools/cmd_recover.c
pseq_CFLAGS = $(AM_CFLAGS) $(JANSSON_CFLAGS)
pseq_LDADD = $(RENDER_LIBS) $(EXPORT_LIBS) $(CAPTURE_LIBS) libpseq.la $(JANSSON_LIBS) $(PTHREAD_LIBS) -lm
# Link libpseq statically into the tool so the build tree needs no wrapper.
pseq_LDFLAGS = $(AM_LDFLAGS) -static
# Area libraries hold C++ (OpenImageIO, OpenVDB shims): link with the C++ driver.
nodist_EXTRA_pseq_SOURCES = tools/link-as-cxx.cc

# The export and conversion commands (their library is in libformat/export.mk).
include tools/export.mk
# The Blender add-on (a zip of Python files; its tests are tests/blender.mk).
include tools/blender/blender.mk
