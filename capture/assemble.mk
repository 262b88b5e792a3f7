# capture/assemble.mk — assembly and calibration (issue 5): raw frames into
# HDR probes and a probe volume, and the calibration estimators. Included
# from capture/local.mk; sources go into libpseq-capture.
libpseq_capture_la_SOURCES += \
	capture/hdr.h \
	capture/hdr.c \
	capture/path.h \
	capture/path.c \
	capture/rig_cube.h \
	capture/rig_cube.c \
	capture/world_map.h \
	capture/world_map.c \
	capture/assemble.h \
	capture/assemble.c \
	capture/assemble_inputs.h \
	capture/assemble_inputs.c \
	capture/assemble_epoch.h \
	capture/assemble_epoch.c \
	capture/nelder_mead.h \
	capture/nelder_mead.c \
	capture/calibrate.h \
	capture/provenance.h \
	capture/provenance.c \
	capture/calibrate_common.h \
	capture/calibrate_common.c \
	capture/calibrate_sphere.c \
	capture/calibrate_rotation.c \
	capture/calibrate_darkflat.c
libpseq_capture_la_CFLAGS += $(PTHREAD_CFLAGS)
libpseq_capture_la_LIBADD += $(PTHREAD_LIBS)

