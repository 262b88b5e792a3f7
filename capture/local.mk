# capture/: sensor and timing model, simulator, recorder, importers, assembly
# and calibration. Library: libpseq-capture (not installed).
noinst_LTLIBRARIES += libpseq-capture.la
libpseq_capture_la_SOURCES = \
	capture/image_io.h \
	capture/image_io.c
libpseq_capture_la_CPPFLAGS = $(AM_CPPFLAGS) -DPSEQ_MODULE_INSTALL_DIR='"$(pkglibdir)"'
libpseq_capture_la_CFLAGS = $(AM_CFLAGS) $(JANSSON_CFLAGS)
libpseq_capture_la_LIBADD = $(JANSSON_LIBS)
CAPTURE_LIBS = libpseq-capture.la $(JANSSON_LIBS)

# OpenImageIO, loaded by image_io.c on first use (see image_io.h).
pkglib_LTLIBRARIES += capture/pseq-oiio.la
capture_pseq_oiio_la_SOURCES = capture/image_io_oiio.cc capture/image_io.h
capture_pseq_oiio_la_CXXFLAGS = $(AM_CXXFLAGS) $(OIIO_CFLAGS) -fvisibility=hidden
capture_pseq_oiio_la_LIBADD = $(OIIO_LIBS)
capture_pseq_oiio_la_LDFLAGS = -module -avoid-version -shared -no-undefined
include capture/io.mk

# The simulator's scene (spec/sim-scene.md) and the JSON readers it shares
# with the rig configuration.
libpseq_capture_la_SOURCES += \
	capture/json_fields.h \
	capture/json_fields.c \
	capture/scene.h \
	capture/scene_internal.h \
	capture/scene.c \
	capture/scene_env.c \
	capture/scene_load.c

# The sensor and timing model (spec/rig.md), the rig, and Fig. 5.
libpseq_capture_la_SOURCES += \
	capture/rng.h \
	capture/sensor_model.h \
	capture/sensor_config.c \
	capture/sensor_timing.c \
	capture/sensor_readout.c \
	capture/rig.h \
	capture/rig_config.c \
	capture/plot.h \
	capture/plot.c \
	capture/fig5.h \
	capture/fig5.c
libpseq_capture_la_CFLAGS += $(CAIRO_CFLAGS)
libpseq_capture_la_LIBADD += $(CAIRO_LIBS)
CAPTURE_LIBS += $(CAIRO_LIBS)
pseq_SOURCES += tools/cmd_plan.c

# The capture simulator (spec/simulator.md) and `pseq capture simulate`.
libpseq_capture_la_SOURCES += \
	capture/data_path.h \
	capture/data_path.c \
	capture/sphere_optics.h \
	capture/sphere_optics.c \
	capture/sim_motion.h \
	capture/sim_motion.c \
	capture/simulate.h \
	capture/simulate.c \
	capture/sim_container.h \
	capture/sim_container.c
libpseq_capture_la_CPPFLAGS += -DPSEQ_PKGDATADIR='"$(pkgdatadir)"' -DPSEQ_SRCDATADIR='"$(abs_top_srcdir)/data"'
libpseq_capture_la_LIBADD += $(PTHREAD_LIBS)
pseq_SOURCES += tools/cmd_capture_simulate.c

# Data the simulator reads at run time: the default scene and its environment.
dist_pkgdata_DATA = data/sim-scene.json
hdridir = $(pkgdatadir)/hdri
dist_hdri_DATA = data/hdri/studio.exr data/hdri/README.md

include capture/assemble.mk
