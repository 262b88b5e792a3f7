// track_solver.cc — the bundle adjustment of `pseq track` over Ceres Solver
// (spec/tracking.md §4), behind the C interface of track_solver.h. The only
// file that includes Ceres or Eigen: their headers are heavy to compile.
// Every exception stops here and becomes a pseq_result_t and a message.
#include "track_solver.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <glog/logging.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <vector>

namespace {

// Bearing residual (spec/tracking.md §4.1): the landmark X = (x, y, z, w)
// seen from a frame at (q, p) along the ray that leaves the sphere at
// `origin` (rig frame): v = R(q)ᵀ·(X_xyz − w·p) − w·origin, whose direction
// should be the sighting's. Residual (v/|v| − d)/σ, three components of
// which two are independent; its norm is the angle (radians) over σ for
// small errors.
struct Bearing {
    double o[3], d[3], inv_sigma;
    template <typename T>
    bool operator()(const T *q, const T *p, const T *X, T *r) const
    {
        T world[3] = { X[0] - X[3] * p[0], X[1] - X[3] * p[1], X[2] - X[3] * p[2] };
        T qc[4] = { q[0], -q[1], -q[2], -q[3] };
        T rig[3];
        ceres::UnitQuaternionRotatePoint(qc, world, rig);
        for (int k = 0; k < 3; k++)
            rig[k] -= X[3] * T(o[k]);
        T n = ceres::sqrt(rig[0] * rig[0] + rig[1] * rig[1] + rig[2] * rig[2]);
        if (!(n > T(1e-12)))
            return false;
        for (int k = 0; k < 3; k++)
            r[k] = (rig[k] / n - T(d[k])) * T(inv_sigma);
        return true;
    }
};

// The same seen at a time between frame i (weight 1 − a) and its neighbour
// j (weight a): the rolling shutter exposes each row at its own time.
// Position interpolated linearly, orientation by normalised linear
// interpolation (within a frame's turn, nlerp and slerp differ by far less
// than the sightings' noise).
struct BearingBetween {
    Bearing b;
    double a;
    template <typename T>
    bool operator()(const T *qi, const T *pi, const T *qj, const T *pj, const T *X, T *r) const
    {
        T s = qi[0] * qj[0] + qi[1] * qj[1] + qi[2] * qj[2] + qi[3] * qj[3] < T(0) ? T(-1) : T(1);
        T q[4], p[3];
        for (int k = 0; k < 4; k++)
            q[k] = T(1 - a) * qi[k] + T(a) * s * qj[k];
        T n = ceres::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        for (int k = 0; k < 4; k++)
            q[k] /= n;
        for (int k = 0; k < 3; k++)
            p[k] = T(1 - a) * pi[k] + T(a) * pj[k];
        return b(q, p, X, r);
    }
};

// Motion prior (§4.2): the change of velocity between neighbouring frames,
// (p₊ − p)/h₁ − (p − p₋)/h₀, scaled by the mean step, over σ.
struct Smooth {
    double a0, a1, scale; // 1/h0, 1/h1, h̄/σ
    template <typename T>
    bool operator()(const T *pm, const T *p, const T *pp, T *r) const
    {
        for (int k = 0; k < 3; k++)
            r[k] = ((pp[k] - p[k]) * T(a1) - (p[k] - pm[k]) * T(a0)) * T(scale);
        return true;
    }
};

// Turn prior (§4.2): the rotation vector from one frame's orientation to the
// next, q₊·q⁻¹, over σ (twice the vector part, sign-corrected, is the
// rotation vector to first order).
struct Turn {
    double inv_sigma;
    template <typename T>
    bool operator()(const T *q0, const T *q1, T *r) const
    {
        T c[4] = { q0[0], -q0[1], -q0[2], -q0[3] }, rel[4];
        ceres::QuaternionProduct(q1, c, rel);
        T s = rel[0] < T(0) ? T(-2) : T(2);
        for (int k = 0; k < 3; k++)
            r[k] = s * rel[k + 1] * T(inv_sigma);
        return true;
    }
};

// Heading prior (§4.2): the rig travels along its own axis `a` (the paper's
// rig points its optical axis along the path, §5.3): the cross product of
// the unit velocity (central difference) with the axis turned into the
// solver frame, over σ.
struct Heading {
    double a[3], inv_sigma;
    template <typename T>
    bool operator()(const T *q, const T *pm, const T *pp, T *r) const
    {
        T v[3] = { pp[0] - pm[0], pp[1] - pm[1], pp[2] - pm[2] };
        T n = ceres::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (!(n > T(1e-15)))
            return false;
        T ax[3] = { T(a[0]), T(a[1]), T(a[2]) }, w[3];
        ceres::UnitQuaternionRotatePoint(q, ax, w);
        r[0] = (v[1] * w[2] - v[2] * w[1]) / n * T(inv_sigma);
        r[1] = (v[2] * w[0] - v[0] * w[2]) / n * T(inv_sigma);
        r[2] = (v[0] * w[1] - v[1] * w[0]) / n * T(inv_sigma);
        return true;
    }
};

// Scale gauge (§4.3): the chord from frame 0 (held at the origin) to the
// last frame is one unit long.
struct Chord {
    template <typename T>
    bool operator()(const T *p, T *r) const
    {
        r[0] = (ceres::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + T(1e-30)) - T(1)) * T(1e4);
        return true;
    }
};

typedef Eigen::Matrix3d M3;
typedef Eigen::Vector3d V3;

V3 vec(const double *a) { return V3(a[0], a[1], a[2]); }

// Rotation matrix → (w, x, y, z).
void to_quat(const M3 &R, double q[4])
{
    Eigen::Quaterniond e(R);
    e.normalize();
    q[0] = e.w(), q[1] = e.x(), q[2] = e.y(), q[3] = e.z();
}

M3 to_matrix(const double q[4])
{
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

struct Solver {
    const pseq_tracker_problem_t &pb;
    std::vector<double> q, p, X; // 4F, 3F, 4L
    std::vector<char> keep;      // per sighting
    std::vector<int> seen;       // sightings per landmark
    double unit;                 // metres → solver units

    explicit Solver(const pseq_tracker_problem_t &b)
        : pb(b), q(4 * b.frame_count), p(3 * b.frame_count), X(4 * b.landmark_count),
          keep(b.obs_count, 1), seen(b.landmark_count, 0), unit(1 / b.chord_m)
    {
    }

    // Initial orientations (§4.4): each frame turned from an earlier one by
    // the rotation (Kabsch's SVD solution of Wahba's problem) that best maps
    // the landmarks both see; distant lights dominate, as their directions do
    // not move with the rig.
    void init_orientations(std::vector<std::vector<size_t>> &by_frame)
    {
        size_t F = pb.frame_count;
        for (size_t i = 0; i < F; i++)
            q[4 * i] = 1, q[4 * i + 1] = q[4 * i + 2] = q[4 * i + 3] = 0;
        for (size_t i = 1; i < F; i++) {
            std::memcpy(&q[4 * i], &q[4 * (i - 1)], 4 * sizeof(double));
            for (size_t back = 1; back <= 10 && back <= i; back++) {
                size_t j = i - back;
                M3 H = M3::Zero();
                int shared = 0;
                V3 first(0, 0, 0);
                int spread = 0;
                M3 Rj = to_matrix(&q[4 * j]);
                for (size_t a : by_frame[i])
                    for (size_t b : by_frame[j])
                        if (pb.obs[a].landmark == pb.obs[b].landmark) {
                            V3 di = vec(pb.obs[a].direction), wj = Rj * vec(pb.obs[b].direction);
                            H += di * wj.transpose();
                            if (!shared)
                                first = di;
                            else if (first.cross(di).norm() > 0.05)
                                spread = 1;
                            shared++;
                        }
                if (shared < 2 || !spread)
                    continue;
                Eigen::JacobiSVD<M3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
                M3 U = svd.matrixU(), V = svd.matrixV();
                M3 D = M3::Identity();
                D(2, 2) = (V * U.transpose()).determinant() < 0 ? -1 : 1;
                to_quat(V * D * U.transpose(), &q[4 * i]);
                break;
            }
        }
    }

    // Initial positions: along the guessed direction of travel, in
    // proportion to time, the chord one unit long.
    void init_positions()
    {
        size_t F = pb.frame_count;
        V3 u = vec(pb.travel_rig0);
        if (!(u.norm() > 0))
            u = V3(0, 0, 1);
        u.normalize();
        double t0 = pb.time_s[0], t1 = pb.time_s[F - 1];
        for (size_t i = 0; i < F; i++) {
            double s = t1 > t0 ? (pb.time_s[i] - t0) / (t1 - t0) : (double)i / (double)(F - 1);
            for (int k = 0; k < 3; k++)
                p[3 * i + k] = s * u[k];
        }
    }

    // Initial landmarks: the point nearest to all its rays (least squares),
    // or a direction at infinity when the rays are nearly parallel (under
    // 2° apart) or meet behind the rig.
    void init_landmarks(std::vector<std::vector<size_t>> &by_landmark)
    {
        for (size_t l = 0; l < pb.landmark_count; l++) {
            M3 A = M3::Zero();
            V3 b(0, 0, 0), mean(0, 0, 0);
            std::vector<V3> dirs;
            for (size_t s : by_landmark[l]) {
                if (!keep[s])
                    continue;
                const pseq_tracker_obs_t &o = pb.obs[s];
                M3 R = to_matrix(&q[4 * o.frame]);
                V3 d = R * vec(o.direction), c = vec(&p[3 * o.frame]) + R * (vec(o.origin) * unit);
                M3 P = M3::Identity() - d * d.transpose();
                A += P;
                b += P * c;
                mean += d;
                dirs.push_back(d);
            }
            double spread = 0;
            for (size_t a = 0; a < dirs.size(); a++)
                for (size_t c = a + 1; c < dirs.size(); c++)
                    spread = std::fmax(spread, std::acos(std::fmin(1.0, dirs[a].dot(dirs[c]))));
            double *x = &X[4 * l];
            int finite = 0;
            if (spread > 2 * M_PI / 180 && dirs.size() >= 2) {
                V3 pt = A.ldlt().solve(b);
                if (pt.allFinite() && (pt - vec(&p[0])).dot(mean) > 0 && pt.norm() < 1e3) {
                    double n = std::sqrt(pt.squaredNorm() + 1);
                    x[0] = pt[0] / n, x[1] = pt[1] / n, x[2] = pt[2] / n, x[3] = 1 / n;
                    finite = 1;
                }
            }
            if (!finite) {
                mean.normalize();
                x[0] = mean[0], x[1] = mean[1], x[2] = mean[2], x[3] = 0;
            }
        }
    }

    // The neighbouring frame a sighting's time leans towards, and how far
    // (0: the frame's own pose).
    size_t neighbour(const pseq_tracker_obs_t &o, double *a) const
    {
        size_t i = o.frame, j = o.dt_s > 0 ? i + 1 : i > 0 ? i - 1 : i;
        *a = 0;
        if (o.dt_s == 0 || j >= pb.frame_count || j == i)
            return i;
        double h = std::fabs(pb.time_s[j] - pb.time_s[i]);
        *a = h > 0 ? std::fmin(1.0, std::fabs(o.dt_s) / h) : 0;
        return j;
    }

    double residual_norm(size_t s)
    {
        const pseq_tracker_obs_t &o = pb.obs[s];
        BearingBetween f;
        for (int k = 0; k < 3; k++)
            f.b.o[k] = o.origin[k] * unit, f.b.d[k] = o.direction[k];
        f.b.inv_sigma = 1;
        size_t j = neighbour(o, &f.a);
        double r[3];
        if (!f(&q[4 * o.frame], &p[3 * o.frame], &q[4 * j], &p[3 * j], &X[4 * o.landmark], r))
            return INFINITY;
        return std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    }

    // One solve over the kept sightings; returns Ceres' summary.
    void build(ceres::Problem &problem)
    {
        size_t F = pb.frame_count;
        std::fill(seen.begin(), seen.end(), 0);
        for (size_t s = 0; s < pb.obs_count; s++)
            if (keep[s])
                seen[pb.obs[s].landmark]++;
        for (size_t s = 0; s < pb.obs_count; s++) {
            const pseq_tracker_obs_t &o = pb.obs[s];
            if (!keep[s] || seen[o.landmark] < 2)
                continue;
            double a;
            size_t j = neighbour(o, &a);
            if (j == o.frame) {
                Bearing *f = new Bearing;
                for (int k = 0; k < 3; k++)
                    f->o[k] = o.origin[k] * unit, f->d[k] = o.direction[k];
                f->inv_sigma = 1 / o.sigma_rad;
                problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Bearing, 3, 4, 3, 4>(f),
                                         new ceres::HuberLoss(3.0), &q[4 * o.frame], &p[3 * o.frame],
                                         &X[4 * o.landmark]);
            } else {
                BearingBetween *f = new BearingBetween;
                for (int k = 0; k < 3; k++)
                    f->b.o[k] = o.origin[k] * unit, f->b.d[k] = o.direction[k];
                f->b.inv_sigma = 1 / o.sigma_rad;
                f->a = a;
                problem.AddResidualBlock(new ceres::AutoDiffCostFunction<BearingBetween, 3, 4, 3, 4, 3, 4>(f),
                                         new ceres::HuberLoss(3.0), &q[4 * o.frame], &p[3 * o.frame], &q[4 * j],
                                         &p[3 * j], &X[4 * o.landmark]);
            }
        }
        if (pb.smooth_accel > 0)
            for (size_t i = 1; i + 1 < F; i++) {
                double h0 = pb.time_s[i] - pb.time_s[i - 1], h1 = pb.time_s[i + 1] - pb.time_s[i];
                if (!(h0 > 0 && h1 > 0))
                    continue;
                Smooth *f = new Smooth{ 1 / h0, 1 / h1, 0.5 * (h0 + h1) / pb.smooth_accel };
                problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Smooth, 3, 3, 3, 3>(f), nullptr,
                                         &p[3 * (i - 1)], &p[3 * i], &p[3 * (i + 1)]);
            }
        if (pb.smooth_turn_rad > 0)
            for (size_t i = 0; i + 1 < F; i++)
                problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Turn, 3, 4, 4>(new Turn{ 1 / pb.smooth_turn_rad }),
                                         nullptr, &q[4 * i], &q[4 * (i + 1)]);
        if (pb.along_axis_rad > 0) {
            V3 a = vec(pb.travel_rig0);
            if (!(a.norm() > 0))
                a = V3(0, 0, 1);
            a.normalize();
            for (size_t i = 0; i < F; i++) {
                size_t lo = i ? i - 1 : 0, hi = i + 1 < F ? i + 1 : F - 1;
                Heading *f = new Heading{ { a[0], a[1], a[2] }, 1 / pb.along_axis_rad };
                problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Heading, 3, 4, 3, 3>(f), nullptr, &q[4 * i],
                                         &p[3 * lo], &p[3 * hi]);
            }
        }
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Chord, 1, 3>(new Chord), nullptr, &p[3 * (F - 1)]);
        for (size_t i = 0; i < F; i++) {
            if (problem.HasParameterBlock(&q[4 * i]))
                problem.SetManifold(&q[4 * i], new ceres::QuaternionManifold);
        }
        for (size_t l = 0; l < pb.landmark_count; l++)
            if (problem.HasParameterBlock(&X[4 * l]))
                problem.SetManifold(&X[4 * l], new ceres::SphereManifold<4>);
        // The gauge (§4.3): frame 0 at the origin, unturned.
        if (problem.HasParameterBlock(&q[0]))
            problem.SetParameterBlockConstant(&q[0]);
        if (problem.HasParameterBlock(&p[0]))
            problem.SetParameterBlockConstant(&p[0]);
    }

    int solve(ceres::Problem &problem)
    {
        ceres::Solver::Options o;
        o.linear_solver_type = ceres::DENSE_SCHUR;
        o.max_num_iterations = pb.max_iterations > 0 ? pb.max_iterations : 200;
        o.num_threads = pb.threads > 0 ? pb.threads : 1;
        o.function_tolerance = 1e-10;
        o.parameter_tolerance = 1e-10;
        o.logging_type = ceres::SILENT;
        ceres::Solver::Summary summary;
        ceres::Solve(o, &problem, &summary);
        return summary.IsSolutionUsable() ? (int)summary.iterations.size() : -1;
    }

    double rms(std::vector<double> *per_frame, std::vector<uint32_t> *count)
    {
        double sum = 0;
        size_t n = 0;
        for (size_t s = 0; s < pb.obs_count; s++) {
            if (!keep[s] || seen[pb.obs[s].landmark] < 2)
                continue;
            double e = residual_norm(s);
            sum += e * e;
            n++;
            if (per_frame) {
                (*per_frame)[pb.obs[s].frame] += e * e;
                (*count)[pb.obs[s].frame]++;
            }
        }
        return n ? std::sqrt(sum / (double)n) : 0;
    }
};

pseq_result_t say(char *message, pseq_result_t rc, const char *what)
{
    if (message)
        std::snprintf(message, PSEQ_MESSAGE_SIZE, "%s", what);
    return rc;
}

pseq_result_t run(const pseq_tracker_problem_t *pb, pseq_tracker_frame_t *frames, double (*landmarks)[4],
                  pseq_tracker_report_t *report, char *message)
{
    if (!pb || !frames || pb->frame_count < 2 || !pb->time_s || !(pb->chord_m > 0) || (pb->obs_count && !pb->obs))
        return say(message, PSEQ_ERR_INVALID_ARGUMENT, "tracking needs at least two frames, their times and a chord length");
    for (size_t s = 0; s < pb->obs_count; s++)
        if (pb->obs[s].frame >= pb->frame_count || pb->obs[s].landmark >= pb->landmark_count ||
            !(pb->obs[s].sigma_rad > 0))
            return say(message, PSEQ_ERR_INVALID_ARGUMENT, "a sighting names no frame or landmark, or has no error");
    // Ceres logs through glog; a failed trial step (which Levenberg–Marquardt
    // answers by damping more) is not the user's business.
    FLAGS_minloglevel = google::GLOG_ERROR;
    Solver S(*pb);
    std::vector<std::vector<size_t>> by_frame(pb->frame_count), by_landmark(pb->landmark_count);
    for (size_t s = 0; s < pb->obs_count; s++) {
        by_frame[pb->obs[s].frame].push_back(s);
        by_landmark[pb->obs[s].landmark].push_back(s);
    }
    S.init_orientations(by_frame);
    S.init_positions();
    S.init_landmarks(by_landmark);
    pseq_tracker_report_t rep{};
    std::fill(S.seen.begin(), S.seen.end(), 2);
    rep.initial_rms_rad = S.rms(nullptr, nullptr);

    // Two passes (§4.5): a robust solve, then without the sightings more than
    // 5σ off (a wrong association, a reflection of a lamp in a surface).
    int iterations = 0;
    for (int pass = 0; pass < 2; pass++) {
        ceres::Problem problem;
        S.build(problem);
        int it = S.solve(problem);
        if (it < 0)
            return say(message, PSEQ_ERR_INVALID_ARGUMENT, "the bundle adjustment found no usable solution: the sightings do not determine the poses");
        iterations += it;
        if (pass == 0)
            for (size_t s = 0; s < pb->obs_count; s++) {
                const pseq_tracker_obs_t &o = pb->obs[s];
                if (S.keep[s] && S.residual_norm(s) * (1 / o.sigma_rad) > 5) {
                    S.keep[s] = 0;
                    rep.outliers++;
                }
            }
        if (rep.outliers == 0)
            break;
    }
    rep.iterations = iterations;
    std::vector<double> sq(pb->frame_count, 0);
    std::vector<uint32_t> cnt(pb->frame_count, 0);
    rep.final_rms_rad = S.rms(&sq, &cnt);

    // Covariances (§4.6): Ceres' inverse of JᵀJ at the solution (SVD, so
    // that a direction the data leave free shows as no information instead
    // of failing), scaled by the reduced χ² so that they follow the
    // residuals actually seen rather than the assumed σ of the sightings.
    ceres::Problem problem;
    S.build(problem);
    double chi2 = 0, dof = 0;
    for (size_t s = 0; s < pb->obs_count; s++)
        if (S.keep[s] && S.seen[pb->obs[s].landmark] >= 2) {
            double e = S.residual_norm(s) / pb->obs[s].sigma_rad;
            chi2 += e * e;
            dof += 2;
        }
    // The mean squared residual per degree of freedom of the sightings
    // (two per sighting), the parameters not subtracted: the priors add
    // information the count of unknowns would not show.
    double factor = dof > 0 ? chi2 / dof : 1;
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = -1;
    co.num_threads = pb->threads > 0 ? pb->threads : 1;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double *, const double *>> blocks;
    for (size_t i = 1; i < pb->frame_count; i++) {
        if (problem.HasParameterBlock(&S.p[3 * i]))
            blocks.push_back({ &S.p[3 * i], &S.p[3 * i] });
        if (problem.HasParameterBlock(&S.q[4 * i]))
            blocks.push_back({ &S.q[4 * i], &S.q[4 * i] });
    }
    rep.covariance_ok = cov.Compute(blocks, &problem);

    for (size_t i = 0; i < pb->frame_count; i++) {
        pseq_tracker_frame_t &f = frames[i];
        std::memset(&f, 0, sizeof f);
        std::memcpy(f.position, &S.p[3 * i], sizeof f.position);
        std::memcpy(f.orientation, &S.q[4 * i], sizeof f.orientation);
        double n = std::sqrt(f.orientation[0] * f.orientation[0] + f.orientation[1] * f.orientation[1] +
                             f.orientation[2] * f.orientation[2] + f.orientation[3] * f.orientation[3]);
        for (int k = 0; k < 4; k++)
            f.orientation[k] /= n;
        f.sightings = cnt[i];
        f.rms_rad = cnt[i] ? std::sqrt(sq[i] / cnt[i]) : 0;
        if (!rep.covariance_ok || i == 0)
            continue;
        double c[9];
        static const int up[6][2] = { { 0, 0 }, { 0, 1 }, { 0, 2 }, { 1, 1 }, { 1, 2 }, { 2, 2 } };
        if (problem.HasParameterBlock(&S.p[3 * i]) && cov.GetCovarianceBlock(&S.p[3 * i], &S.p[3 * i], c))
            for (int k = 0; k < 6; k++)
                f.position_cov[k] = factor * c[3 * up[k][0] + up[k][1]];
        // Ceres' quaternion tangent δ turns by 2|δ|: the rotation vector is 2δ.
        if (problem.HasParameterBlock(&S.q[4 * i]) &&
            cov.GetCovarianceBlockInTangentSpace(&S.q[4 * i], &S.q[4 * i], c))
            for (int k = 0; k < 6; k++)
                f.rotation_cov[k] = 4 * factor * c[3 * up[k][0] + up[k][1]];
    }
    if (landmarks)
        for (size_t l = 0; l < pb->landmark_count; l++)
            std::memcpy(landmarks[l], &S.X[4 * l], sizeof landmarks[l]);
    if (report)
        *report = rep;
    return PSEQ_OK;
}

} // namespace

extern "C" pseq_result_t pseq_tracker_solve(const pseq_tracker_problem_t *problem, pseq_tracker_frame_t *frames,
                                            double (*landmarks)[4], pseq_tracker_report_t *report,
                                            char message[PSEQ_MESSAGE_SIZE])
{
    try {
        return run(problem, frames, landmarks, report, message);
    } catch (const std::bad_alloc &) {
        return say(message, PSEQ_ERR_OUT_OF_MEMORY, "out of memory in the bundle adjustment");
    } catch (const std::exception &e) {
        char what[PSEQ_MESSAGE_SIZE];
        std::snprintf(what, sizeof what, "bundle adjustment: %s", e.what());
        return say(message, PSEQ_ERR_INVALID_ARGUMENT, what);
    } catch (...) {
        return say(message, PSEQ_ERR_INVALID_ARGUMENT, "bundle adjustment: an unknown exception");
    }
}
