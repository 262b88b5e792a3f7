# tests/render.mk: tests of render (added as the work lands).
