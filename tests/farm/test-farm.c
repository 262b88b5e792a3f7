/* test-farm.c — libformat/farm without a cluster: which tasks are still to
 * do as files appear, Slurm's --array lists, and the batch script — run by
 * /bin/sh, whose parsing is the independent truth that every argument
 * reaches its task as it was given (quotes, spaces, $, newlines). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include <unistd.h>

#include "libformat/farm/pseq_farm.h"

static char folder[] = "/tmp/pseq-test-farm.XXXXXX";

static void touch(const char *name)
{
    char path[256];
    snprintf(path, sizeof path, "%s/%s", folder, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fclose(f);
}

static void test_array_spec(void **state)
{
    (void)state;
    const uint8_t todo[] = { 1, 1, 1, 0, 1, 0, 1, 1 }, none[] = { 0, 0, 0 };
    char text[64];
    assert_int_equal(pseq_farm_array_spec(todo, 8, text, sizeof text), 9);
    assert_string_equal(text, "0-2,4,6-7");
    assert_int_equal(pseq_farm_array_spec(none, 3, text, sizeof text), 0);
    assert_string_equal(text, "");
    /* too small: the length it needs, and nothing half-written */
    assert_int_equal(pseq_farm_array_spec(todo, 8, text, 4), 9);
    assert_string_equal(text, "0-2");
}

/* Two bands of frames 0 and 1 (render tasks 0, 1: band 0 and band 1 of
 * both frames) and one join per frame, reading that frame's two bands. */
static void two_stage_farm(pseq_farm_t *f)
{
    char message[PSEQ_MESSAGE_SIZE];
    assert_int_equal(chdir(folder), 0);
    assert_int_equal(pseq_farm_init(f, "farm", message), PSEQ_OK);
    size_t render, join;
    assert_int_equal(pseq_farm_add_stage(f, "render", &render), PSEQ_OK);
    assert_int_equal(pseq_farm_add_stage(f, "join", &join), PSEQ_OK);
    const char *argv[] = { "true", NULL };
    const char *band0[] = { "f0.b0", "f1.b0" }, *band1[] = { "f0.b1", "f1.b1" };
    assert_int_equal(pseq_farm_add_task(f, render, "band 0", argv, band0, 2, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_farm_add_task(f, render, "band 1", argv, band1, 2, NULL, 0), PSEQ_OK);
    const char *in0[] = { "f0.b0", "f0.b1" }, *in1[] = { "f1.b0", "f1.b1" }, *out0[] = { "f0" }, *out1[] = { "f1" };
    assert_int_equal(pseq_farm_add_task(f, join, "frame 0", argv, out0, 1, in0, 2), PSEQ_OK);
    assert_int_equal(pseq_farm_add_task(f, join, "frame 1", argv, out1, 1, in1, 2), PSEQ_OK);
}

static void test_todo(void **state)
{
    (void)state;
    pseq_farm_t f;
    two_stage_farm(&f);
    uint8_t r[2], j[2], *todo[PSEQ_FARM_MAX_STAGES] = { r, j };
    /* nothing there: everything */
    assert_int_equal(pseq_farm_todo(&f, todo), 4);
    /* band 0 of both frames done: band 1 and the joins */
    touch("f0.b0");
    touch("f1.b0");
    assert_int_equal(pseq_farm_todo(&f, todo), 3);
    assert_int_equal(r[0], 0);
    assert_int_equal(r[1], 1);
    /* frame 0 joined and band 1 of frame 1 there, but not of frame 0: band 1
     * is not needed for frame 0 any more, and frame 1 needs only its join */
    touch("f0");
    touch("f1.b1");
    assert_int_equal(pseq_farm_todo(&f, todo), 1);
    assert_int_equal(r[1], 0);
    assert_int_equal(j[0], 0);
    assert_int_equal(j[1], 1);
    /* frame 1 joined, its bands removed: nothing */
    touch("f1");
    unlink("f1.b0");
    unlink("f1.b1");
    assert_int_equal(pseq_farm_todo(&f, todo), 0);
    /* frame 0 gone again, its band 1 never made: band 1 (which makes both
     * frames' band 1) and frame 0's join */
    unlink("f0");
    assert_int_equal(pseq_farm_todo(&f, todo), 2);
    assert_int_equal(r[0], 0);
    assert_int_equal(r[1], 1);
    assert_int_equal(j[0], 1);
    assert_int_equal(j[1], 0);
    pseq_farm_free(&f);
}

/* Run the script as Slurm would for array index `index`; its output. */
static void run_script(const char *script, int index, char *out, size_t size)
{
    char path[256], command[512];
    snprintf(path, sizeof path, "%s/script.sh", folder);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(script, f);
    fclose(f);
    snprintf(command, sizeof command, "SLURM_ARRAY_TASK_ID=%d /bin/sh %s 2>&1", index, path);
    FILE *p = popen(command, "r");
    assert_non_null(p);
    size_t n = fread(out, 1, size - 1, p);
    out[n] = 0;
    pclose(p);
}

static void test_script(void **state)
{
    (void)state;
    pseq_farm_t f;
    char message[PSEQ_MESSAGE_SIZE];
    assert_int_equal(chdir(folder), 0);
    assert_int_equal(pseq_farm_init(&f, "farm", message), PSEQ_OK);
    snprintf(f.partition, sizeof f.partition, "gpu");
    f.cpus_per_task = 3;
    size_t stage;
    assert_int_equal(pseq_farm_add_stage(&f, "render", &stage), PSEQ_OK);
    const char *plain[] = { "/usr/bin/printf", "[%s]", "a", NULL };
    const char *hostile[] = { "/usr/bin/printf", "[%s]", "it's", "two words", "$HOME", "back\\slash", "new\nline",
                              "\"q\"", "", NULL };
    const char *none[] = { NULL };
    assert_int_equal(pseq_farm_add_task(&f, stage, "plain", plain, none, 0, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_farm_add_task(&f, stage, "hostile", hostile, none, 0, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_farm_add_task(&f, stage, "skipped", plain, none, 0, NULL, 0), PSEQ_OK);
    const uint8_t todo[] = { 1, 1, 0 };
    char *script = pseq_farm_script(&f, stage, todo, "");
    assert_non_null(script);
    char want[8400];
    snprintf(want, sizeof want, "#SBATCH --job-name=%s\n#SBATCH --array=0-1\n#SBATCH --output=%s/logs/render-%%A_%%a.log\n"
             "#SBATCH --chdir=%s\n#SBATCH --cpus-per-task=3\n#SBATCH --no-requeue\n#SBATCH --partition=gpu\ncase",
             f.job_name, f.dir, f.workdir);
    assert_non_null(strstr(script, want));
    assert_null(strstr(script, "--dependency"));
    char out[1024];
    run_script(script, 0, out, sizeof out);
    assert_string_equal(out, "[a]");
    run_script(script, 1, out, sizeof out);
    assert_string_equal(out, "[it's][two words][$HOME][back\\slash][new\nline][\"q\"][]");
    /* an index not in this submission is refused, not run */
    run_script(script, 2, out, sizeof out);
    assert_non_null(strstr(out, "pseq farm: no task 2 in"));
    free(script);
    /* a dependent stage waits for its job and is cancelled when it fails */
    script = pseq_farm_script(&f, stage, todo, "123");
    assert_non_null(strstr(script, "#SBATCH --dependency=afterok:123\n#SBATCH --kill-on-invalid-dep=yes\n"));
    free(script);
    pseq_farm_free(&f);
}

int main(void)
{
    if (!mkdtemp(folder))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_array_spec),
        cmocka_unit_test(test_todo),
        cmocka_unit_test(test_script),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    char command[128];
    snprintf(command, sizeof command, "rm -rf '%s'", folder);
    if (system(command) != 0)
        failed++;
    return failed;
}
