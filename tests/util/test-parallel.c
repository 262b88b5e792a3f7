/* test-parallel.c — the one parallel-for (libformat/util/parallel.h): in both
 * modes every item runs exactly once, chunked pieces are the ones the
 * header's formula gives, dynamic pieces are grain-sized and aligned, a
 * thread number never runs two pieces at once, and thread counts are capped.
 * The expected pieces are computed here from the header's contract, not by
 * the code under test. */
#include <setjmp.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include "libformat/util/parallel.h"

#define MAX_COUNT 5000

struct record {
    size_t count;
    atomic_int runs[MAX_COUNT];       /* times each item ran */
    atomic_int busy[PSEQ_MAX_THREADS]; /* pieces running now, per thread number */
    atomic_int pieces_of[PSEQ_MAX_THREADS];
    atomic_int overlap, bad_thread;
    size_t begin_of[PSEQ_MAX_THREADS], end_of[PSEQ_MAX_THREADS]; /* chunked: each thread's one piece */
    /* dynamic: every piece seen */
    atomic_size_t pieces;
    size_t piece_begin[MAX_COUNT], piece_end[MAX_COUNT];
    int limit; /* highest thread number allowed + 1 */
};

static void note(void *user, size_t begin, size_t end, int thread)
{
    struct record *r = user;
    if (thread < 0 || thread >= r->limit) {
        atomic_fetch_add(&r->bad_thread, 1);
        return;
    }
    if (atomic_fetch_add(&r->busy[thread], 1) != 0)
        atomic_fetch_add(&r->overlap, 1);
    atomic_fetch_add(&r->pieces_of[thread], 1);
    r->begin_of[thread] = begin;
    r->end_of[thread] = end;
    size_t k = atomic_fetch_add(&r->pieces, 1);
    r->piece_begin[k] = begin;
    r->piece_end[k] = end;
    for (size_t i = begin; i < end; i++)
        atomic_fetch_add(&r->runs[i], 1);
    /* Long enough that the threads really overlap. */
    struct timespec ts = { 0, 20000 };
    nanosleep(&ts, NULL);
    atomic_fetch_sub(&r->busy[thread], 1);
}

static struct record *fresh(size_t count, int threads)
{
    struct record *r = calloc(1, sizeof *r);
    assert_non_null(r);
    r->count = count;
    int t = threads < 1 ? 1 : threads > PSEQ_MAX_THREADS ? PSEQ_MAX_THREADS : threads;
    r->limit = t;
    return r;
}

static void every_item_once(const struct record *r)
{
    for (size_t i = 0; i < r->count; i++)
        if (r->runs[i] != 1)
            fail_msg("item %zu of %zu ran %d times", i, r->count, (int)r->runs[i]);
    for (size_t i = r->count; i < MAX_COUNT; i++)
        assert_int_equal(r->runs[i], 0);
    assert_int_equal(r->overlap, 0);
    assert_int_equal(r->bad_thread, 0);
}

static void test_chunked_pieces(void **state)
{
    (void)state;
    static const size_t counts[] = { 1, 2, 3, 7, 64, 65, 100, 4999 };
    static const int threads[] = { 0, 1, 2, 3, 8, 64, 200 };
    for (size_t a = 0; a < sizeof counts / sizeof *counts; a++)
        for (size_t b = 0; b < sizeof threads / sizeof *threads; b++) {
            size_t n = counts[a];
            struct record *r = fresh(n, threads[b]);
            /* T: the request, capped at PSEQ_MAX_THREADS and at the count. */
            size_t T = (size_t)r->limit < n ? (size_t)r->limit : n;
            pseq_parallel_for(threads[b], n, note, r);
            every_item_once(r);
            for (size_t t = 0; t < (size_t)PSEQ_MAX_THREADS; t++) {
                if (t >= T) {
                    assert_int_equal(r->pieces_of[t], 0);
                    continue;
                }
                assert_int_equal(r->pieces_of[t], 1);
                /* piece t = [n·t/T, n·(t+1)/T) */
                assert_int_equal(r->begin_of[t], n * t / T);
                assert_int_equal(r->end_of[t], n * (t + 1) / T);
            }
            free(r);
        }
}

static void test_dynamic_pieces(void **state)
{
    (void)state;
    static const size_t counts[] = { 1, 5, 16, 17, 1000, 4999 };
    static const size_t grains[] = { 0, 1, 3, 16, 5000 };
    static const int threads[] = { 1, 2, 4, 64, 1000 };
    for (size_t a = 0; a < sizeof counts / sizeof *counts; a++)
        for (size_t g = 0; g < sizeof grains / sizeof *grains; g++)
            for (size_t b = 0; b < sizeof threads / sizeof *threads; b++) {
                size_t n = counts[a], grain = grains[g] ? grains[g] : 1;
                struct record *r = fresh(n, threads[b]);
                pseq_parallel_for_dynamic(threads[b], n, grains[g], note, r);
                every_item_once(r);
                /* Pieces of `grain` items from multiples of it, the last cut at n. */
                size_t pieces = atomic_load(&r->pieces);
                assert_int_equal(pieces, (n + grain - 1) / grain);
                for (size_t k = 0; k < pieces; k++) {
                    size_t begin = r->piece_begin[k], end = r->piece_end[k];
                    assert_int_equal(begin % grain, 0);
                    assert_int_equal(end, begin + grain < n ? begin + grain : n);
                }
                free(r);
            }
}

static void test_nothing_to_do(void **state)
{
    (void)state;
    struct record *r = fresh(0, 4);
    pseq_parallel_for(4, 0, note, r);
    pseq_parallel_for_dynamic(4, 0, 8, note, r);
    assert_int_equal(atomic_load(&r->pieces), 0);
    free(r);
}

static void test_thread_counts(void **state)
{
    (void)state;
    int cpus = pseq_cpu_count();
    assert_true(cpus >= 1 && cpus <= PSEQ_MAX_THREADS);
    assert_int_equal(pseq_thread_count(0), cpus);
    assert_int_equal(pseq_thread_count(-3), cpus);
    assert_int_equal(pseq_thread_count(1), 1);
    assert_int_equal(pseq_thread_count(7), 7);
    assert_int_equal(pseq_thread_count(PSEQ_MAX_THREADS + 1), PSEQ_MAX_THREADS);
    assert_int_equal(pseq_thread_count(4096), PSEQ_MAX_THREADS);
}

int main(int argc, char **argv)
{
    /* cpu-count.sh asks for the count alone, to compare with nproc(1). */
    if (argc == 2 && strcmp(argv[1], "--cpu-count") == 0) {
        printf("%d\n", pseq_cpu_count());
        return 0;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_chunked_pieces),
        cmocka_unit_test(test_dynamic_pieces),
        cmocka_unit_test(test_nothing_to_do),
        cmocka_unit_test(test_thread_counts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
