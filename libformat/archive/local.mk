# libformat/archive/: libpseq-archive, the archive of many containers
# catalogued in SQLite (`pseq archive`, spec/archive.md). Its own library so
# that libpseq keeps needing only zstd and xxhash: this one adds libsqlite3
# and OpenSSL's libcrypto (SHA-256). Uses libpseq's public API only.
noinst_LTLIBRARIES += libpseq-archive.la
libpseq_archive_la_SOURCES = \
	libformat/archive/pseq_archive.h \
	libformat/archive/archive_internal.h \
	libformat/archive/catalog.c \
	libformat/archive/digest.c \
	libformat/archive/describe.c \
	libformat/archive/add.c \
	libformat/archive/query.c \
	libformat/archive/scrub.c \
	libformat/archive/bagit.c \
	libformat/archive/rebuild.c
libpseq_archive_la_CFLAGS = $(AM_CFLAGS) $(SQLITE3_CFLAGS) $(LIBCRYPTO_CFLAGS) $(XXHASH_CFLAGS)
libpseq_archive_la_LIBADD = $(SQLITE3_LIBS) $(LIBCRYPTO_LIBS) $(XXHASH_LIBS)
ARCHIVE_LIBS = libpseq-archive.la $(SQLITE3_LIBS) $(LIBCRYPTO_LIBS) $(XXHASH_LIBS)
