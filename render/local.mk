# render/: light lookups (environment, environment1D), sampling, the renderer.
RENDER_LIBS =
