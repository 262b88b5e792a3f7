# render/: light lookups (environment, environment1D), sampling, the renderer.
# Library: libpseq-render (not installed); it uses libformat and its folders
# (util, imageio, export's headers), never capture/.
noinst_LTLIBRARIES += libpseq-render.la
libpseq_render_la_SOURCES = \
	render/env_internal.h \
	render/texel.h \
	render/env_position.h \
	render/env_volume.c \
	render/env1d.c \
	render/env_batch.h \
	render/env_batch.c \
	render/env_batch_avx2.c \
	render/pseq_env3d.h \
	render/env_lightfield.c \
	render/depth_proxy.h \
	render/depth_proxy.c \
	render/depth_occluder.c \
	render/pseq_light.h \
	render/dist2d.h \
	render/dist2d.c \
	render/dir_tables.c \
	render/light.c \
	render/pseq_render.h \
	render/render_internal.h \
	render/sampler.h \
	render/primitives.h \
	render/shapes.c \
	render/bvh.c \
	render/bsdf.h \
	render/bsdf.c \
	render/camera.c \
	render/lookup_queue.h \
	render/lookup_queue.c \
	render/integrator.c \
	render/scene.c \
	render/render_frame.c \
	render/obj.c \
	render/pseq_env_light.h \
	render/env_light.c \
	render/env_light_store.c \
	render/env_sources.c \
	render/env_blob.c \
	render/pseq_light_export.h \
	render/light_export.c

# The scene file (spec/scene.md) and the lighting bake that export writes.
libpseq_render_la_SOURCES += \
	render/scene_file.h \
	render/scene_file.c \
	render/env_radiance.h \
	render/env_radiance.c \
	render/pseq_lighting.h \
	render/lighting_quadrature.h \
	render/lighting_quadrature.c \
	render/lighting_volume.c

# Writing renders (spec/scene.md §8): float RGBA EXR and tone-mapped PNG, and
# what a band of a tiled render was rendered with.
libpseq_render_la_SOURCES += \
	render/render_output.h \
	render/render_output.c \
	render/render_band.h \
	render/render_band.c \
	render/render_names.h \
	render/render_names.c
libpseq_render_la_CFLAGS = $(AM_CFLAGS) $(JANSSON_CFLAGS)
libpseq_render_la_LIBADD = $(PTHREAD_LIBS) -lm
RENDER_LIBS = libpseq-render.la $(ARCHIVE_LIBS) $(EXPORT_LIBS) $(IMAGEIO_LIBS) $(JANSSON_LIBS) -lm

