# tests/assemble.mk: tests of assemble (added as the work lands).
