# libformat/farm/: running pieces of work as Slurm job arrays (issue 16):
# batch scripts, sbatch/squeue, what is missing, resubmission. Not
# installed; it runs Slurm's clients and uses libpseq only.
noinst_LTLIBRARIES += libpseq-farm.la
libpseq_farm_la_SOURCES = \
	libformat/farm/pseq_farm.h \
	libformat/farm/farm_internal.h \
	libformat/farm/farm_command.c \
	libformat/farm/farm_plan.c \
	libformat/farm/farm_script.c \
	libformat/farm/farm_slurm.c \
	libformat/farm/farm_run.c
libpseq_farm_la_CFLAGS = $(AM_CFLAGS)
libpseq_farm_la_LIBADD = -lm
FARM_LIBS = libpseq-farm.la
