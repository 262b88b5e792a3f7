// track_solver.cc — the bundle adjustment of `pseq track` over Ceres Solver
// (spec/tracking.md §4), behind the C interface of track_solver.h. The only
// file that includes Ceres or Eigen: their headers are heavy to compile.
// Every exception stops here and becomes a pseq_result_t and a message.
#include "track_solver.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <vector>

namespace {

// Bearing residual (spec/tracking.md §4.1): the landmark X = (x, y, z, w)
// seen from a frame at (q, p) along the ray that leaves the sphere at
// `origin` (metres, rig frame; k solver units per metre): v = R(q)ᵀ·(X_xyz −
// w·p) − w·k·origin, whose direction should be the sighting's. Residual
// (v/|v| − d)/σ, three components of which two are independent; its norm is
// the angle (radians) over σ for small errors.
struct Bearing {
    double o[3], d[3], inv_sigma;
    template <typename T>
    bool operator()(const T *q, const T *p, const T *X, const T *k, T *r) const
    {
        T world[3] = { X[0] - X[3] * p[0], X[1] - X[3] * p[1], X[2] - X[3] * p[2] };
        T qc[4] = { q[0], -q[1], -q[2], -q[3] };
        T rig[3];
        ceres::UnitQuaternionRotatePoint(qc, world, rig);
        for (int c = 0; c < 3; c++)
            rig[c] -= X[3] * k[0] * T(o[c]);
        T n = ceres::sqrt(rig[0] * rig[0] + rig[1] * rig[1] + rig[2] * rig[2]);
        if (!(n > T(1e-12)))
            return false;
        for (int c = 0; c < 3; c++)
            r[c] = (rig[c] / n - T(d[c])) * T(inv_sigma);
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
    bool operator()(const T *qi, const T *pi, const T *qj, const T *pj, const T *X, const T *k, T *r) const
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
        return b(q, p, X, k, r);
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

// Level (§4.3, two known points): frame 0's rig +y lies in the plane of the
// chord and up, i.e. has no component along their normal n.
struct Level {
    double n[3];
    template <typename T>
    bool operator()(const T *q, T *r) const
    {
        T y[3] = { T(0), T(1), T(0) }, w[3];
        ceres::UnitQuaternionRotatePoint(q, y, w);
        r[0] = (w[0] * T(n[0]) + w[1] * T(n[1]) + w[2] * T(n[2])) * T(1e4);
        return true;
    }
};

// Length gauge (§4.3, a known path length): the sum of the steps between
// frames is one unit. One parameter block per frame.
struct Arc {
    int frames;
    template <typename T>
    bool operator()(T const *const *p, T *r) const
    {
        T sum(0);
        for (int i = 1; i < frames; i++) {
            T d2(1e-30);
            for (int c = 0; c < 3; c++)
                d2 += (p[i][c] - p[i - 1][c]) * (p[i][c] - p[i - 1][c]);
            sum += ceres::sqrt(d2);
        }
        r[0] = (sum - T(1)) * T(1e4);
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
    double k;                    // solver units per metre of the origins: 1/chord_m unless free_k
    int gauge;                   // PSEQ_TRACKER_ANCHOR_*: the gauge build() fixes (§4.3)
    double level_n[3];           // ANCHOR_POINTS: the normal of the plane frame 0's rig +y stays in
    int free_k;                  // k a parameter (the sphere's check, §5.1)
    double weight;               // multiplies every sighting's 1/σ (the covariance's, §4.6)
    int robust;                  // Huber loss on the sightings
    std::vector<ceres::ResidualBlockId> sight_ids, prior_ids, gauge_ids; // of the last build()
    double prior_weight;         // multiplies every prior's 1/σ (the covariance's, §4.6)

    explicit Solver(const pseq_tracker_problem_t &b)
        : pb(b), q(4 * b.frame_count), p(3 * b.frame_count), X(4 * b.landmark_count),
          keep(b.obs_count, 1), seen(b.landmark_count, 0), k(1 / b.chord_m), gauge(PSEQ_TRACKER_ANCHOR_NONE),
          level_n{ 0, 0, 0 }, free_k(0), weight(1), robust(1), prior_weight(1)
    {
    }
    // Initial orientations (§4.4): each frame turned from an earlier one by
    // the rotation (Kabsch's SVD solution of Wahba's problem) that best maps
    // the landmarks both see. Distant lights should rule it, as their
    // directions do not move with the rig, while a lamp's parallax would turn
    // the frames with it and the chain add that up: so each rotation is
    // reweighted (iteratively reweighted least squares, ten rounds), every
    // landmark by 1/(r² + (0.1°)²), r its angle off the last round's rotation
    // (at first, off the earlier frame's orientation: between frames the rig
    // turns less than a lamp's parallax moves it).
    void init_orientations(std::vector<std::vector<size_t>> &by_frame)
    {
        size_t F = pb.frame_count;
        const double floor = 0.1 * M_PI / 180;
        for (size_t i = 0; i < F; i++)
            q[4 * i] = 1, q[4 * i + 1] = q[4 * i + 2] = q[4 * i + 3] = 0;
        std::vector<V3> from, to;
        for (size_t i = 1; i < F; i++) {
            std::memcpy(&q[4 * i], &q[4 * (i - 1)], 4 * sizeof(double));
            for (size_t back = 1; back <= 10 && back <= i; back++) {
                size_t j = i - back;
                M3 Rj = to_matrix(&q[4 * j]);
                from.clear(), to.clear();
                int spread = 0;
                for (size_t a : by_frame[i])
                    for (size_t b : by_frame[j])
                        if (pb.obs[a].landmark == pb.obs[b].landmark) {
                            from.push_back(vec(pb.obs[a].direction));
                            to.push_back(Rj * vec(pb.obs[b].direction));
                            spread |= from[0].cross(from.back()).norm() > 0.05;
                        }
                if (from.size() < 2 || !spread)
                    continue;
                // The first weights take the frames as turned alike (the
                // directions' own change), unless a turn lies between them.
                bool turn = false;
                for (size_t t = j; t < i; t++)
                    turn |= across_turn(t);
                std::vector<double> w(from.size(), 1);
                if (!turn)
                    for (size_t n = 0; n < from.size(); n++) {
                        double r = (Rj * from[n]).cross(to[n]).norm();
                        w[n] = 1 / (r * r + floor * floor);
                    }
                M3 R = M3::Identity();
                for (int round = 0; round < 10; round++) {
                    M3 H = M3::Zero();
                    for (size_t n = 0; n < from.size(); n++)
                        H += w[n] * from[n] * to[n].transpose();
                    Eigen::JacobiSVD<M3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
                    M3 U = svd.matrixU(), V = svd.matrixV();
                    M3 D = M3::Identity();
                    D(2, 2) = (V * U.transpose()).determinant() < 0 ? -1 : 1;
                    R = V * D * U.transpose();
                    for (size_t n = 0; n < from.size(); n++) {
                        double r = (R * from[n]).cross(to[n]).norm();
                        w[n] = 1 / (r * r + floor * floor);
                    }
                }
                to_quat(R, &q[4 * i]);
                break;
            }
        }
    }

    // Initial positions (§4.4): along the guessed direction of travel, in
    // proportion to time, the chord one unit long. A path with a turn
    // (`turned`) may come back on itself and its passes lie side by side,
    // which no walk can guess: there the positions are solved from the
    // lamps (place_by_lamps), the path one unit long, and the first solve
    // holds that length (the gauge of a known length) instead of the chord,
    // which a first guess cannot know.
    void init_positions(const std::vector<std::vector<size_t>> &by_landmark)
    {
        size_t F = pb.frame_count;
        V3 u = vec(pb.travel_rig0);
        if (!(u.norm() > 0))
            u = V3(0, 0, 1);
        u.normalize();
        double t0 = pb.time_s[0], t1 = pb.time_s[F - 1];
        for (size_t i = 0; i < F; i++) {
            double s = t1 > t0 ? (pb.time_s[i] - t0) / (t1 - t0) : (double)i / (double)(F - 1);
            for (int c = 0; c < 3; c++)
                p[3 * i + c] = s * u[c];
        }
        bool any_turn = false;
        for (size_t i = 0; i + 1 < F; i++)
            any_turn |= across_turn(i);
        if (!any_turn)
            return;
        // The unit is the path's length now, in metres unknown until the
        // anchor (§5): the mirror's parallax (the origins, millimetres) is
        // left out until then.
        double k_was = k;
        k = 0;
        if (place_by_lamps(by_landmark, u))
            gauge = PSEQ_TRACKER_ANCHOR_LENGTH;
        else
            k = k_was;
    }

    // The positions, the orientations being known, from every sighting of a
    // lamp (a landmark whose directions turned into the solver frame spread
    // over more than 2°): its point X lies on the sighting's ray,
    // [R·d]×·(X − p − R·o·k) = 0, linear in the positions and the points;
    // with the motion prior where it holds (not across a turn), p_0 = 0 and
    // the rig's progress along its own travel axis, Σ (p_{i+1} − p_i)·R_i·u,
    // one unit, the least-squares solution (sparse normal equations). Then
    // scaled to a path one unit long. False (positions untouched) when the
    // lamps and priors leave it undetermined.
    bool place_by_lamps(const std::vector<std::vector<size_t>> &by_landmark, const V3 &u)
    {
        size_t F = pb.frame_count;
        std::vector<long> col(pb.landmark_count, -1);
        long n = 3 * (long)(F - 1);
        for (size_t l = 0; l < pb.landmark_count; l++) {
            std::vector<V3> dirs;
            for (size_t s : by_landmark[l])
                dirs.push_back(to_matrix(&q[4 * pb.obs[s].frame]) * vec(pb.obs[s].direction));
            double spread = 0;
            for (size_t a = 0; a < dirs.size(); a++)
                for (size_t c = a + 1; c < dirs.size(); c++)
                    spread = std::fmax(spread, std::acos(std::fmin(1.0, dirs[a].dot(dirs[c]))));
            if (spread > 2 * M_PI / 180)
                col[l] = n, n += 3;
        }
        std::vector<Eigen::Triplet<double>> t;
        std::vector<double> rhs;
        long row = 0;
        auto put = [&](long r, long c, double v) {
            if (c >= 0 && v != 0)
                t.emplace_back((int)r, (int)c, v);
        };
        auto pcol = [](size_t i) { return i ? 3 * (long)(i - 1) : -1L; }; // p_0 = 0 is no unknown
        for (size_t s = 0; s < pb.obs_count; s++) {
            const pseq_tracker_obs_t &o = pb.obs[s];
            if (col[o.landmark] < 0)
                continue;
            M3 R = to_matrix(&q[4 * o.frame]);
            V3 d = R * vec(o.direction), off = R * vec(o.origin) * k;
            M3 D;
            D << 0, -d[2], d[1], d[2], 0, -d[0], -d[1], d[0], 0;
            D /= o.sigma_rad;
            V3 b = D * off;
            for (int r = 0; r < 3; r++) {
                for (int c = 0; c < 3; c++) {
                    put(row + r, col[o.landmark] + c, D(r, c));
                    if (pcol(o.frame) >= 0)
                        put(row + r, pcol(o.frame) + c, -D(r, c));
                }
                rhs.push_back(b[r]);
            }
            row += 3;
        }
        if (pb.smooth_accel > 0)
            for (size_t i = 1; i + 1 < F; i++) {
                double h0 = pb.time_s[i] - pb.time_s[i - 1], h1 = pb.time_s[i + 1] - pb.time_s[i];
                if (!(h0 > 0 && h1 > 0) || across_turn(i - 1) || across_turn(i))
                    continue;
                double w = 0.5 * (h0 + h1) / pb.smooth_accel;
                for (int c = 0; c < 3; c++) {
                    if (pcol(i - 1) >= 0)
                        put(row, pcol(i - 1) + c, w / h0);
                    put(row, pcol(i) + c, -w * (1 / h0 + 1 / h1));
                    put(row, pcol(i + 1) + c, w / h1);
                    rhs.push_back(0);
                    row++;
                }
            }
        const double progress_weight = 1e4;
        for (size_t i = 0; i + 1 < F; i++) {
            V3 v = to_matrix(&q[4 * i]) * u * progress_weight;
            for (int c = 0; c < 3; c++) {
                put(row, pcol(i + 1) + c, v[c]);
                if (pcol(i) >= 0)
                    put(row, pcol(i) + c, -v[c]);
            }
        }
        rhs.push_back(progress_weight);
        row++;
        Eigen::SparseMatrix<double> A(row, n);
        A.setFromTriplets(t.begin(), t.end());
        Eigen::Map<Eigen::VectorXd> y(rhs.data(), (long)rhs.size());
        Eigen::SparseMatrix<double> N = A.transpose() * A;
        Eigen::VectorXd g = A.transpose() * y;
        Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(N);
        if (ldlt.info() != Eigen::Success)
            return false;
        Eigen::VectorXd x = ldlt.solve(g);
        if (ldlt.info() != Eigen::Success || !x.allFinite())
            return false;
        double arc = 0;
        for (size_t i = 1; i < F; i++)
            arc += (x.segment<3>(pcol(i)) - (i > 1 ? V3(x.segment<3>(pcol(i - 1))) : V3(0, 0, 0))).norm();
        if (!(arc > 0) || !std::isfinite(arc))
            return false;
        for (size_t i = 1; i < F; i++)
            for (int c = 0; c < 3; c++)
                p[3 * i + c] = x[pcol(i) + c] / arc;
        p[0] = p[1] = p[2] = 0;
        return true;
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
                V3 d = R * vec(o.direction), c = vec(&p[3 * o.frame]) + R * (vec(o.origin) * k);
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

    // Whether the rig turned between frames i and i + 1 (the problem's
    // `turned`): the priors and interpolation that assume smooth motion stop
    // there.
    bool across_turn(size_t i) const { return pb.turned && i + 1 < pb.frame_count && pb.turned[i + 1]; }

    // The neighbouring frame a sighting's time leans towards, and how far
    // (0: the frame's own pose).
    size_t neighbour(const pseq_tracker_obs_t &o, double *a) const
    {
        size_t i = o.frame, j = o.dt_s > 0 ? i + 1 : i > 0 ? i - 1 : i;
        *a = 0;
        if (o.dt_s == 0 || j >= pb.frame_count || j == i || across_turn(i < j ? i : j))
            return i;
        double h = std::fabs(pb.time_s[j] - pb.time_s[i]);
        *a = h > 0 ? std::fmin(1.0, std::fabs(o.dt_s) / h) : 0;
        return j;
    }

    double residual_norm(size_t s)
    {
        const pseq_tracker_obs_t &o = pb.obs[s];
        BearingBetween f;
        for (int c = 0; c < 3; c++)
            f.b.o[c] = o.origin[c], f.b.d[c] = o.direction[c];
        f.b.inv_sigma = 1;
        size_t j = neighbour(o, &f.a);
        double r[3];
        if (!f(&q[4 * o.frame], &p[3 * o.frame], &q[4 * j], &p[3 * j], &X[4 * o.landmark], &k, r))
            return INFINITY;
        return std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    }

    // The problem over the kept sightings, the priors and the gauge.
    void build(ceres::Problem &problem)
    {
        size_t F = pb.frame_count;
        sight_ids.clear(), prior_ids.clear(), gauge_ids.clear();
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
            ceres::LossFunction *loss = robust ? new ceres::HuberLoss(3.0) : nullptr;
            if (j == o.frame) {
                Bearing *f = new Bearing;
                for (int c = 0; c < 3; c++)
                    f->o[c] = o.origin[c], f->d[c] = o.direction[c];
                f->inv_sigma = weight / o.sigma_rad;
                sight_ids.push_back(problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Bearing, 3, 4, 3, 4, 1>(f),
                                                             loss, &q[4 * o.frame], &p[3 * o.frame],
                                                             &X[4 * o.landmark], &k));
            } else {
                BearingBetween *f = new BearingBetween;
                for (int c = 0; c < 3; c++)
                    f->b.o[c] = o.origin[c], f->b.d[c] = o.direction[c];
                f->b.inv_sigma = weight / o.sigma_rad;
                f->a = a;
                sight_ids.push_back(problem.AddResidualBlock(
                    new ceres::AutoDiffCostFunction<BearingBetween, 3, 4, 3, 4, 3, 4, 1>(f), loss, &q[4 * o.frame],
                    &p[3 * o.frame], &q[4 * j], &p[3 * j], &X[4 * o.landmark], &k));
            }
        }
        if (pb.smooth_accel > 0)
            for (size_t i = 1; i + 1 < F; i++) {
                double h0 = pb.time_s[i] - pb.time_s[i - 1], h1 = pb.time_s[i + 1] - pb.time_s[i];
                if (!(h0 > 0 && h1 > 0) || across_turn(i - 1) || across_turn(i))
                    continue;
                Smooth *f = new Smooth{ 1 / h0, 1 / h1, prior_weight * 0.5 * (h0 + h1) / pb.smooth_accel };
                prior_ids.push_back(problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Smooth, 3, 3, 3, 3>(f), nullptr,
                                         &p[3 * (i - 1)], &p[3 * i], &p[3 * (i + 1)]));
            }
        if (pb.smooth_turn_rad > 0)
            for (size_t i = 0; i + 1 < F; i++)
                if (!across_turn(i))
                    prior_ids.push_back(problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Turn, 3, 4, 4>(new Turn{ prior_weight / pb.smooth_turn_rad }),
                                             nullptr, &q[4 * i], &q[4 * (i + 1)]));
        if (pb.along_axis_rad > 0) {
            V3 a = vec(pb.travel_rig0);
            if (!(a.norm() > 0))
                a = V3(0, 0, 1);
            a.normalize();
            for (size_t i = 0; i < F; i++) {
                size_t lo = i && !across_turn(i - 1) ? i - 1 : i, hi = i + 1 < F && !across_turn(i) ? i + 1 : i;
                if (lo == hi)
                    continue;
                Heading *f = new Heading{ { a[0], a[1], a[2] }, prior_weight / pb.along_axis_rad };
                prior_ids.push_back(problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Heading, 3, 4, 3, 3>(f), nullptr, &q[4 * i],
                                         &p[3 * lo], &p[3 * hi]));
            }
        }
        // The gauge (§4.3).
        if (gauge == PSEQ_TRACKER_ANCHOR_NONE)
            gauge_ids.push_back(problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Chord, 1, 3>(new Chord), nullptr, &p[3 * (F - 1)]));
        else if (gauge == PSEQ_TRACKER_ANCHOR_POINTS)
            gauge_ids.push_back(problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Level, 1, 4>(
                                         new Level{ { level_n[0], level_n[1], level_n[2] } }),
                                     nullptr, &q[0]));
        else {
            ceres::DynamicAutoDiffCostFunction<Arc, 8> *f =
                new ceres::DynamicAutoDiffCostFunction<Arc, 8>(new Arc{ (int)F });
            std::vector<double *> blocks;
            for (size_t i = 0; i < F; i++) {
                f->AddParameterBlock(3);
                blocks.push_back(&p[3 * i]);
            }
            f->SetNumResiduals(1);
            gauge_ids.push_back(problem.AddResidualBlock(f, nullptr, blocks));
        }
        for (size_t i = 0; i < F; i++) {
            if (problem.HasParameterBlock(&q[4 * i]))
                problem.SetManifold(&q[4 * i], new ceres::QuaternionManifold);
        }
        for (size_t l = 0; l < pb.landmark_count; l++)
            if (problem.HasParameterBlock(&X[4 * l]))
                problem.SetManifold(&X[4 * l], new ceres::SphereManifold<4>);
        if (problem.HasParameterBlock(&p[0]))
            problem.SetParameterBlockConstant(&p[0]);
        if (gauge != PSEQ_TRACKER_ANCHOR_POINTS && problem.HasParameterBlock(&q[0]))
            problem.SetParameterBlockConstant(&q[0]);
        if (gauge == PSEQ_TRACKER_ANCHOR_POINTS && problem.HasParameterBlock(&p[3 * (F - 1)]))
            problem.SetParameterBlockConstant(&p[3 * (F - 1)]);
        if (problem.HasParameterBlock(&k)) {
            if (free_k)
                problem.SetParameterLowerBound(&k, 0, 1e-3 / pb.chord_m);
            else
                problem.SetParameterBlockConstant(&k);
        }
    }

    // Place the solution as the anchor asks (§5) — a similarity transform,
    // under which the sightings' fit and the priors do not change — and fix
    // the gauge there, so that the covariances are of the anchored poses:
    // two known points pin the first and last positions, not frame 0's
    // orientation (only its roll, by the level rule).
    void anchor()
    {
        size_t F = pb.frame_count;
        if (pb.anchor == PSEQ_TRACKER_ANCHOR_POINTS) {
            V3 c = vec(&p[3 * (F - 1)]), e = vec(pb.anchor_dir), up = vec(pb.anchor_up);
            double len = c.norm();
            e.normalize();
            Eigen::Quaterniond A1 = Eigen::Quaterniond::FromTwoVectors(c / len, e);
            V3 y0 = A1 * (to_matrix(&q[0]) * V3(0, 1, 0));
            V3 un = y0 - y0.dot(e) * e, upn = up - up.dot(e) * e;
            double ang = std::atan2(e.dot(un.cross(upn)), un.dot(upn));
            Eigen::Quaterniond A = Eigen::Quaterniond(Eigen::AngleAxisd(ang, e)) * A1;
            M3 R = A.toRotationMatrix();
            for (size_t i = 0; i < F; i++) {
                V3 pi = R * vec(&p[3 * i]) / len;
                for (int c2 = 0; c2 < 3; c2++)
                    p[3 * i + c2] = pi[c2];
                Eigen::Quaterniond qi = A * Eigen::Quaterniond(q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]);
                qi.normalize();
                q[4 * i] = qi.w(), q[4 * i + 1] = qi.x(), q[4 * i + 2] = qi.y(), q[4 * i + 3] = qi.z();
            }
            for (size_t l = 0; l < pb.landmark_count; l++) {
                double *x = &X[4 * l];
                V3 xl = R * vec(x) / len;
                double n = std::sqrt(xl.squaredNorm() + x[3] * x[3]);
                x[0] = xl[0] / n, x[1] = xl[1] / n, x[2] = xl[2] / n, x[3] /= n;
            }
            for (int c2 = 0; c2 < 3; c2++)
                p[3 * (F - 1) + c2] = e[c2];
            k = 1 / pb.chord_m;
            V3 n = e.cross(upn).normalized();
            level_n[0] = n[0], level_n[1] = n[1], level_n[2] = n[2];
        } else if (pb.anchor == PSEQ_TRACKER_ANCHOR_LENGTH) {
            double arc = 0;
            for (size_t i = 1; i < F; i++)
                arc += (vec(&p[3 * i]) - vec(&p[3 * (i - 1)])).norm();
            // The unit is now the path's length, which is what chord_m gives here.
            rescale(arc);
        } else if (gauge != PSEQ_TRACKER_ANCHOR_NONE) {
            // Solved with the path's length as the unit (a path with a turn,
            // init_positions): back to the chord.
            rescale(vec(&p[3 * (F - 1)]).norm());
        }
        gauge = pb.anchor;
    }

    // The solution with `unit` old units as the new unit (positions and
    // landmarks, the homogeneous points kept on the unit 3-sphere), and the
    // origins' units per metre from the chord (§4.1).
    void rescale(double unit)
    {
        for (size_t i = 0; i < 3 * pb.frame_count; i++)
            p[i] /= unit;
        for (size_t l = 0; l < pb.landmark_count; l++) {
            double *x = &X[4 * l];
            double n = std::sqrt((x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) / (unit * unit) + x[3] * x[3]);
            x[0] /= unit * n, x[1] /= unit * n, x[2] /= unit * n, x[3] /= n;
        }
        k = 1 / pb.chord_m;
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

    // A fresh problem from the current state, solved: its iterations, or −1.
    int solve_fresh()
    {
        ceres::Problem problem;
        build(problem);
        return solve(problem);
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

    // Variance factors of the sightings and of the priors (their σ are s
    // times the assumed), by variance-component estimation (§4.6; Förstner
    // 1979, Koch 1999 §3.6): s_g² = χ²_g / r_g for each group g, with r_g =
    // n_g − w_g·tr(A_g N⁺) its redundancy (n_g its residuals, A_g = J_gᵀJ_g,
    // N = Σ w_g A_g + the gauge's, w_g = 1/s_g²), iterated. A sighting that
    // alone fixes a pose (one lamp and the heading prior fix a frame's place
    // along the path) shows no residual whatever its error: its redundancy,
    // not its count, is what the residuals measure. The gauge is not a group:
    // it is exact.
    void variance_factors(ceres::Problem &problem, double chi2_s, double n_s, double chi2_p, double n_p,
                          double *s2_s, double *s2_p)
    {
        *s2_s = *s2_p = 1;
        std::vector<double *> all, blocks;
        problem.GetParameterBlocks(&all);
        for (double *b : all)
            if (!problem.IsParameterBlockConstant(b))
                blocks.push_back(b);
        ceres::Problem::EvaluateOptions eo;
        eo.parameter_blocks = blocks;
        eo.apply_loss_function = false;
        ceres::CRSMatrix J[3];
        const std::vector<ceres::ResidualBlockId> *ids[3] = { &sight_ids, &prior_ids, &gauge_ids };
        int n = 0;
        for (const double *b : blocks)
            n += problem.ParameterBlockTangentSize(b);
        typedef Eigen::SparseMatrix<double> SpM;
        SpM Jg[3], A[3];
        for (int g = 0; g < 3; g++) {
            Jg[g].resize(0, n);
            if (!ids[g]->empty()) {
                eo.residual_blocks = *ids[g];
                if (!problem.Evaluate(eo, nullptr, nullptr, nullptr, &J[g]))
                    return;
                std::vector<Eigen::Triplet<double>> t;
                for (int r = 0; r < J[g].num_rows; r++)
                    for (int a = J[g].rows[r]; a < J[g].rows[r + 1]; a++)
                        t.emplace_back(r, J[g].cols[a], J[g].values[a]);
                Jg[g].resize(J[g].num_rows, n);
                Jg[g].setFromTriplets(t.begin(), t.end());
            }
            A[g] = SpM(Jg[g].transpose()) * Jg[g];
        }
        double ws = 1, wp = 1;
        // The factors settle to 0.1 % in a few rounds. Each needs the
        // redundancies, so tr(A_g N⁻¹).
        for (int it = 0; it < 10; it++) {
            double hs, hp;
            if (!redundancy_sparse(A, Jg, ws, wp, n, &hs, &hp))
                redundancy_dense(A, ws, wp, &hs, &hp);
            double rs = n_s - hs, rp = n_p - hp;
            double ns2 = rs > 1 ? chi2_s / rs : *s2_s, np2 = rp > 1 ? chi2_p / rp : *s2_p;
            if (!(ns2 > 0) || !std::isfinite(ns2) || !(np2 > 0) || !std::isfinite(np2))
                break;
            int done = std::fabs(ns2 - *s2_s) < 1e-3 * *s2_s && std::fabs(np2 - *s2_p) < 1e-3 * *s2_p;
            *s2_s = ns2, *s2_p = np2, ws = 1 / ns2, wp = 1 / np2;
            if (done)
                break;
        }
    }

    // w_s·tr(A_s N⁻¹) and w_p·tr(A_p N⁻¹), N = w_s A_s + w_p A_p + A_gauge.
    // N is sparse — a frame couples only to its neighbours (the priors) and
    // to the landmarks it sees — so it is factored (sparse LDLᵀ) and the
    // priors' and the gauge's traces are taken from solves against their
    // Jacobians' rows (tr(A N⁻¹) = Σ_r J_r N⁻¹ J_rᵀ), in chunks of columns;
    // the sightings' follows from Σ_g w_g tr(A_g N⁻¹) = tr(I) = n. One solve
    // per prior residual instead of an O(n³) dense eigendecomposition (on 200
    // frames 50 s became a second). False when N is singular (a direction
    // the data leave free): then the dense pseudo-inverse.
    static bool redundancy_sparse(const Eigen::SparseMatrix<double> A[3], const Eigen::SparseMatrix<double> Jg[3],
                                  double ws, double wp, int n, double *hs, double *hp)
    {
        Eigen::SparseMatrix<double> N = ws * A[0] + wp * A[1] + A[2];
        Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(N);
        if (ldlt.info() != Eigen::Success)
            return false;
        const Eigen::VectorXd &D = ldlt.vectorD();
        if (D.size() != n || !(D.minCoeff() > 1e-12 * D.cwiseAbs().maxCoeff()))
            return false;
        double tr[2] = { 0, 0 };
        const int chunk = 256;
        for (int g = 1; g < 3; g++) {
            Eigen::SparseMatrix<double> Jt = Jg[g].transpose();
            for (int c0 = 0; c0 < Jt.cols(); c0 += chunk) {
                int nc = std::min(chunk, (int)Jt.cols() - c0);
                Eigen::MatrixXd B = Eigen::MatrixXd(Jt.middleCols(c0, nc));
                Eigen::MatrixXd X = ldlt.solve(B);
                if (ldlt.info() != Eigen::Success)
                    return false;
                tr[g - 1] += B.cwiseProduct(X).sum();
            }
        }
        *hp = wp * tr[0];
        *hs = n - *hp - tr[1];
        return std::isfinite(*hs) && std::isfinite(*hp);
    }

    // The same by the pseudo-inverse from a dense eigendecomposition of N:
    // tr(A N⁺) = Σ_j inv_j · v_jᵀ A v_j, eigenvalues under 1e-12 of the
    // largest taken as zero. O(n³).
    static void redundancy_dense(const Eigen::SparseMatrix<double> A[3], double ws, double wp, double *hs, double *hp)
    {
        Eigen::MatrixXd As(A[0]), Ap(A[1]), Ag(A[2]);
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(ws * As + wp * Ap + Ag);
        const Eigen::VectorXd &lam = es.eigenvalues();
        double cut = 1e-12 * lam.cwiseAbs().maxCoeff();
        Eigen::VectorXd inv = lam.unaryExpr([cut](double l) { return l > cut ? 1 / l : 0.0; });
        const Eigen::MatrixXd &V = es.eigenvectors();
        *hs = ws * ((V.transpose() * As * V).diagonal().cwiseProduct(inv)).sum();
        *hp = wp * ((V.transpose() * Ap * V).diagonal().cwiseProduct(inv)).sum();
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
    S.init_positions(by_landmark);
    S.init_landmarks(by_landmark);
    pseq_tracker_report_t rep{};
    std::fill(S.seen.begin(), S.seen.end(), 2);
    rep.initial_rms_rad = S.rms(nullptr, nullptr);

    // Two passes (§4.5): a robust solve, then without the sightings more than
    // 5σ off (a wrong association, a reflection of a lamp in a surface).
    int iterations = 0;
    for (int pass = 0; pass < 2; pass++) {
        int it = S.solve_fresh();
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
    // Into the anchor's frame and gauge (§4.3, §5), and solved there (it is
    // already the optimum up to the gauge; with a known length the unit of
    // the origins is now right).
    int solved_gauge = S.gauge;
    S.anchor();
    if (pb->anchor != PSEQ_TRACKER_ANCHOR_NONE || solved_gauge != PSEQ_TRACKER_ANCHOR_NONE) {
        int it = S.solve_fresh();
        if (it < 0)
            return say(message, PSEQ_ERR_INVALID_ARGUMENT, "the bundle adjustment found no usable solution in the anchor's frame");
        iterations += it;
    }
    rep.iterations = iterations;
    std::vector<double> sq(pb->frame_count, 0);
    std::vector<uint32_t> cnt(pb->frame_count, 0);
    rep.final_rms_rad = S.rms(&sq, &cnt);

    // Covariances (§4.6): Ceres' inverse of JᵀJ at the solution (SVD, so
    // that a direction the data leave free shows as no information instead
    // of failing), of the plain least-squares problem (the outliers are
    // gone; the Huber loss would make it depend on where the residuals
    // fall), in the anchor's gauge, with the σ of the sightings and of the
    // priors as their residuals show them (variance_factors).
    double chi2 = 0, nres = 0;
    for (size_t s = 0; s < pb->obs_count; s++)
        if (S.keep[s] && S.seen[pb->obs[s].landmark] >= 2) {
            double e = S.residual_norm(s) / pb->obs[s].sigma_rad;
            chi2 += e * e;
            nres += 2; // three components, two independent (a direction)
        }
    S.robust = 0;
    double s2_s, s2_p;
    {
        ceres::Problem unit;
        S.build(unit);
        // χ² of the priors at their stated σ: the whole cost less the sightings'.
        double cost = 0;
        unit.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
        int n_p = 0;
        for (ceres::ResidualBlockId id : S.prior_ids)
            n_p += unit.GetCostFunctionForResidualBlock(id)->num_residuals();
        S.variance_factors(unit, chi2, nres, 2 * cost - chi2, n_p, &s2_s, &s2_p);
        rep.sigma_scale = std::sqrt(s2_s);
        rep.prior_sigma_scale = std::sqrt(s2_p);
    }
    // The covariance of the problem with the σ as estimated.
    S.weight = 1 / std::sqrt(s2_s);
    S.prior_weight = 1 / std::sqrt(s2_p);
    ceres::Problem problem;
    S.build(problem);
    std::vector<std::pair<const double *, const double *>> blocks;
    for (size_t i = 0; i < pb->frame_count; i++) {
        if (problem.HasParameterBlock(&S.p[3 * i]) && !problem.IsParameterBlockConstant(&S.p[3 * i]))
            blocks.push_back({ &S.p[3 * i], &S.p[3 * i] });
        if (problem.HasParameterBlock(&S.q[4 * i]) && !problem.IsParameterBlockConstant(&S.q[4 * i]))
            blocks.push_back({ &S.q[4 * i], &S.q[4 * i] });
    }
    // Sparse QR first (the Jacobian is sparse: its cost grows with the
    // frames, not their cube); a Jacobian the data leave rank-deficient
    // makes it fail, and then the SVD's pseudo-inverse shows the free
    // directions as no information.
    ceres::Covariance::Options co;
    co.apply_loss_function = false;
    co.num_threads = pb->threads > 0 ? pb->threads : 1;
    co.algorithm_type = ceres::SPARSE_QR;
    std::unique_ptr<ceres::Covariance> cov(new ceres::Covariance(co));
    rep.covariance_ok = cov->Compute(blocks, &problem);
    if (!rep.covariance_ok) {
        co.algorithm_type = ceres::DENSE_SVD;
        co.null_space_rank = -1;
        cov.reset(new ceres::Covariance(co));
        rep.covariance_ok = cov->Compute(blocks, &problem);
    }
    for (size_t i = 0; i < pb->frame_count; i++) {
        pseq_tracker_frame_t &f = frames[i];
        std::memset(&f, 0, sizeof f);
        std::memcpy(f.position, &S.p[3 * i], sizeof f.position);
        std::memcpy(f.orientation, &S.q[4 * i], sizeof f.orientation);
        double n = std::sqrt(f.orientation[0] * f.orientation[0] + f.orientation[1] * f.orientation[1] +
                             f.orientation[2] * f.orientation[2] + f.orientation[3] * f.orientation[3]);
        for (int c = 0; c < 4; c++)
            f.orientation[c] /= n;
        f.sightings = cnt[i];
        f.rms_rad = cnt[i] ? std::sqrt(sq[i] / cnt[i]) : 0;
        if (!rep.covariance_ok)
            continue;
        double c[9];
        static const int up[6][2] = { { 0, 0 }, { 0, 1 }, { 0, 2 }, { 1, 1 }, { 1, 2 }, { 2, 2 } };
        if (problem.HasParameterBlock(&S.p[3 * i]) && !problem.IsParameterBlockConstant(&S.p[3 * i]) &&
            cov->GetCovarianceBlock(&S.p[3 * i], &S.p[3 * i], c)) {
            for (int m = 0; m < 6; m++)
                f.position_cov[m] = c[3 * up[m][0] + up[m][1]];
        }
        // Ceres' quaternion tangent δ turns by 2|δ|: the rotation vector is 2δ.
        if (problem.HasParameterBlock(&S.q[4 * i]) && !problem.IsParameterBlockConstant(&S.q[4 * i]) &&
            cov->GetCovarianceBlockInTangentSpace(&S.q[4 * i], &S.q[4 * i], c))
            for (int m = 0; m < 6; m++)
                f.rotation_cov[m] = 4 * c[3 * up[m][0] + up[m][1]];
    }
    if (landmarks)
        for (size_t l = 0; l < pb->landmark_count; l++)
            std::memcpy(landmarks[l], &S.X[4 * l], sizeof landmarks[l]);
    // The sphere's check (§5.1): how well the mirror's own parallax — the
    // origins, metres from the sphere's known radius — fixes the metres per
    // unit: its σ with the poses as solved (the information the sightings
    // hold about it), and the value it takes when it is fitted as well.
    rep.unit_m = pb->chord_m;
    if (pb->fit_scale) {
        S.free_k = 1;
        ceres::Problem kp;
        S.build(kp);
        ceres::Covariance kcov(co);
        std::vector<std::pair<const double *, const double *>> kb = { { &S.k, &S.k } };
        double kk = 0;
        if (kp.HasParameterBlock(&S.k) && kcov.Compute(kb, &kp) && kcov.GetCovarianceBlock(&S.k, &S.k, &kk))
            rep.unit_sigma_m = std::sqrt(std::fmax(0, kk)) * pb->chord_m * pb->chord_m;
        S.robust = 1;
        if (S.solve_fresh() >= 0)
            rep.unit_fit_m = 1 / S.k;
    }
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

extern "C" int pseq_tracker_rotation(const double (*from)[3], const double (*to)[3], size_t n, double q[4])
{
    // Kabsch's SVD solution of Wahba's problem, as the start of §4.4.
    if (n < 2)
        return 0;
    M3 H = M3::Zero();
    for (size_t i = 0; i < n; i++)
        H += vec(from[i]) * vec(to[i]).transpose();
    Eigen::JacobiSVD<M3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    M3 U = svd.matrixU(), V = svd.matrixV(), D = M3::Identity();
    D(2, 2) = (V * U.transpose()).determinant() < 0 ? -1 : 1;
    to_quat(V * D * U.transpose(), q);
    return std::isfinite(q[0]);
}
