# tests/capture.mk: tests of capture (added as the work lands).
