# capture/: sensor and timing model, simulator, recorder, importers, assembly
# and calibration. Library: libpseq-capture (not installed).
# It uses libformat and its folders (util, imageio), never render/.
noinst_LTLIBRARIES += libpseq-capture.la
libpseq_capture_la_SOURCES =
libpseq_capture_la_CPPFLAGS = $(AM_CPPFLAGS)
libpseq_capture_la_CFLAGS = $(AM_CFLAGS) $(JANSSON_CFLAGS)
libpseq_capture_la_LIBADD = $(JANSSON_LIBS)
CAPTURE_LIBS = libpseq-capture.la $(JANSSON_LIBS)
include capture/io.mk

# The simulator's scene (spec/sim-scene.md).
libpseq_capture_la_SOURCES += \
	capture/scene.h \
	capture/scene_internal.h \
	capture/scene.c \
	capture/scene_env.c \
	capture/scene_load.c

# The sensor and timing model (spec/rig.md), the rig, and Fig. 5.
libpseq_capture_la_SOURCES += \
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
CAPTURE_LIBS += $(CAIRO_LIBS) $(IMAGEIO_LIBS)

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
	capture/sim_container.c \
	capture/truth_volume.h \
	capture/truth_volume.c
libpseq_capture_la_CPPFLAGS += -DPSEQ_PKGDATADIR='"$(pkgdatadir)"' -DPSEQ_SRCDATADIR='"$(abs_top_srcdir)/data"'
libpseq_capture_la_LIBADD += $(PTHREAD_LIBS)

# Data the simulator reads at run time: the default scene and its environment.
dist_pkgdata_DATA = data/sim-scene.json data/offplane-scene.json
hdridir = $(pkgdatadir)/hdri
dist_hdri_DATA = data/hdri/studio.exr data/hdri/README.md

include capture/assemble.mk
include capture/track.mk
