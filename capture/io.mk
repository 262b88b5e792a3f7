# capture/io.mk — the capture I/O part of capture/: tracking CSV and poses,
# the raw camera stream, the recorder and the importers (included from
# capture/local.mk; sources go into libpseq-capture).
libpseq_capture_la_SOURCES += \
	capture/pose.h \
	capture/pose.c \
	capture/tracking_csv.h \
	capture/tracking_csv.c
libpseq_capture_la_SOURCES += \
	capture/raw_stream.h \
	capture/raw_stream.c
libpseq_capture_la_CFLAGS += $(XXHASH_CFLAGS)
libpseq_capture_la_SOURCES += \
	capture/recorder.h \
	capture/recorder.c \
	capture/record_pipeline.h \
	capture/record_pipeline.c
libpseq_capture_la_SOURCES += \
	capture/image_sequence.h \
	capture/image_sequence.c \
	capture/importer.h \
	capture/importer.c
