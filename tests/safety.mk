# tests/safety.mk: what happens around the files (issue 12): an output that
# names its input, signals, and the temporaries a killed run leaves.
TESTS += tests/safety/same-path.sh tests/safety/signals.sh
EXTRA_DIST += tests/safety/same-path.sh tests/safety/signals.sh tests/safety/scene.sh
