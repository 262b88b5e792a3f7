# tests/farm.mk: `pseq farm` on a real Slurm (tests/farm/slurm.sh starts its
# own munged, slurmctld and slurmd). Not in `make check`, whose tests run in
# parallel and need no daemons: `make check-farm` runs it and fails when it
# was skipped (a farm test that silently skips proves nothing); .ci/run runs
# both.
EXTRA_DIST += tests/farm/slurm.sh
check-farm: pseq$(EXEEXT) tests/render/make-volume$(EXEEXT)
	@$(AM_TESTS_ENVIRONMENT) $(SHELL) $(srcdir)/tests/farm/slurm.sh; rc=$$?; \
	if [ $$rc -eq 0 ]; then echo "PASS: tests/farm/slurm.sh"; \
	elif [ $$rc -eq 77 ]; then echo "FAIL: tests/farm/slurm.sh was skipped: install slurm-wlm and munge (./setup.sh)"; exit 1; \
	else echo "FAIL: tests/farm/slurm.sh"; exit 1; fi
.PHONY: check-farm

# The farm library without a cluster (in `make check`).
check_PROGRAMS += tests/farm/test-farm
TESTS += tests/farm/test-farm
tests_farm_test_farm_SOURCES = tests/farm/test-farm.c
tests_farm_test_farm_CFLAGS = $(TESTCFLAGS)
tests_farm_test_farm_LDADD = libpseq-farm.la $(TESTLIBS)
tests_farm_test_farm_LDFLAGS = $(TESTLDFLAGS)
