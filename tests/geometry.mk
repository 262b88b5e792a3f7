# tests/geometry.mk: tests of the mappings and mirror-sphere geometry (libformat/mapping.c).
