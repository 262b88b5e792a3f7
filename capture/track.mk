# `pseq track` (spec/tracking.md): landmarks in the probe images, their
# association across frames (C), and the bundle adjustment over Ceres Solver
# (capture/track_solver.cc, the one file that includes Ceres and Eigen).
# A library of its own, so that only what tracks links Ceres; without Ceres
# (configure says so) the solver is replaced by one that says what to install.
noinst_LTLIBRARIES += libpseq-track.la
libpseq_track_la_SOURCES = \
	capture/track.h \
	capture/track.c \
	capture/track_detect.h \
	capture/track_detect.c \
	capture/track_associate.h \
	capture/track_associate.c \
	capture/track_bridge.h \
	capture/track_bridge.c \
	capture/track_solver.h
libpseq_track_la_CPPFLAGS = $(AM_CPPFLAGS)
libpseq_track_la_CFLAGS = $(AM_CFLAGS)
libpseq_track_la_CXXFLAGS = $(AM_CXXFLAGS) $(CERES_CFLAGS)
if HAVE_CERES
libpseq_track_la_SOURCES += capture/track_solver.cc
else
libpseq_track_la_SOURCES += capture/track_solver_absent.c
endif
libpseq_track_la_LIBADD = $(CERES_LIBS)
TRACK_LIBS = libpseq-track.la $(CERES_LIBS)
