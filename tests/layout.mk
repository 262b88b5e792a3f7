# tests/layout.mk: the folder rules of the layout (tests/layout/deps.sh).
TESTS += tests/layout/deps.sh
EXTRA_DIST += tests/layout/deps.sh
