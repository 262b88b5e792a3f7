# render/: light lookups (environment, environment1D), sampling, the renderer.
# Library: libpseq-render (not installed); it uses libformat only.
noinst_LTLIBRARIES += libpseq-render.la
libpseq_render_la_SOURCES = \
	render/pseq_env.h \
	render/env_internal.h \
	render/texel.h \
	render/env_volume.c \
	render/env1d.c \
	render/env_batch.c \
	render/pseq_light.h \
	render/dist2d.h \
	render/dist2d.c \
	render/dir_tables.c \
	render/light.c \
	render/render_parallel.h \
	render/render_parallel.c \
	render/pseq_render.h \
	render/render_internal.h \
	render/rng.h \
	render/geometry.h \
	render/shapes.c \
	render/bvh.c \
	render/bsdf.h \
	render/bsdf.c \
	render/camera.c \
	render/integrator.c \
	render/scene.c \
	render/render_frame.c \
	render/obj.c \
	render/pseq_env_light.h \
	render/env_light.c \
	render/env_sources.c \
	render/env_blob.c
libpseq_render_la_CFLAGS = $(AM_CFLAGS)
libpseq_render_la_LIBADD = $(PTHREAD_LIBS) -lm
RENDER_LIBS = libpseq-render.la

# `pseq render` and the Fig. 9 / Fig. 7 commands (tools layer: JSON, images, simulator).
pseq_SOURCES += \
	tools/cmd_render.c \
	tools/scene_file.h \
	tools/scene_file.c \
	tools/render_output.h \
	tools/render_output.c \
	tools/render_band.h \
	tools/render_band.c \
	tools/truth_volume.h \
	tools/truth_volume.c \
	tools/image_sheet.h \
	tools/image_sheet.c \
	tools/fig_common.h \
	tools/fig_common.c \
	tools/cmd_fig9.c \
	tools/cmd_fig7.c
pseq_CFLAGS += $(CAIRO_CFLAGS)
