# tests/format.mk
