# tests/export.mk: tests of export (added as the work lands).
