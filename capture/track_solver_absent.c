/* track_solver_absent.c — pseq_tracker_solve when configure found no Ceres
 * Solver: everything else builds, and `pseq track` says what to install. */
#include "track_solver.h"

#include "libformat/util/message.h"

pseq_result_t pseq_tracker_solve(const pseq_tracker_problem_t *problem, pseq_tracker_frame_t *frames,
                                 double (*landmarks)[4], pseq_tracker_report_t *report,
                                 char message[PSEQ_MESSAGE_SIZE])
{
    (void)problem, (void)frames, (void)landmarks, (void)report;
    return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_UNSUPPORTED,
                    "this pseq was built without Ceres Solver: install libceres-dev, then ./configure and make");
}

int pseq_tracker_rotation(const double (*from)[3], const double (*to)[3], size_t n, double q[4])
{
    (void)from, (void)to, (void)n, (void)q;
    return 0;
}
