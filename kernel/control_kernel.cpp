// boomplan's compiled control step: the plain cycle of boomplan.control.TipController.step
// below Python (boomplan._control_kernel).
//
// Per cycle: FK + the world-aligned tip Jacobian (Pinocchio's C++ API), the bounds on q̇
// (viable position bound, speed, acceleration, direction locks, held joints, the slew's
// tip-speed cap), the pump-budget row (with the pending joints' share set aside), the
// obstacle damper rows while the last measurement may be reused (rows.py's reuse rule),
// the speed cap and singularity slow-down of the scale, eq. (18)'s weights, the task QP
// solved by DAQP (vendored C sources, warm-started, answers checked against their bounds
// and rows, then clipped), the status, and the integration of q.
//
// When the rows cannot be reused it measures afresh as DamperRows._measure does (coal's
// C++ API on the same capsules and obstacle shapes; its distances are those the Python
// bindings give), and the Python side copies the measurement back when it next needs it.
//
// It mutates no Python state: it writes its results into buffers the Python side bound
// at construction and answers a code. Everything rare is left to the Python path (the
// reference), which then runs the whole cycle itself: a phase change (a move's start, a
// stop, a new direction, at rest), the first obstacle measurement, a failed or doubtful
// solve, waking dormant joints, a scale held below 1 by the limits (its reason in words),
// the slack form. Rules (working set, directions) and Python's obstacle measurements are
// loaded when they change. Units: SI, radians.

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody.hpp>

#include <coal/collision_data.h>
#include <coal/distance.h>
#include <coal/shape/geometric_shapes.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "chain_model.hpp"

extern "C" {
#include "api.h"
#include "constants.h"
#include "types.h"
#include "utils.h"
}

namespace nb = nanobind;

namespace {

using Vector = Eigen::VectorXd;
using Array1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Array2 = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Out1 = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Out2 = nb::ndarray<double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

constexpr int kDaqpEquality = 5;  // DAQP's sense of an equality row
constexpr double kDaqpInfinity = 1e30;

// Answers of cycle(): a status of the cycle done here, or kFallback (nothing changed:
// the Python path runs the cycle).
enum Status { kFallback = -1, kIdle = 0, kTracking = 1, kDeadband = 2, kBraking = 3, kLimited = 4 };
// Flags of a cycle done here: the Python side calls MoveRules.lock_moved / switch.
// kMeasured: the kernel measured the obstacle distances (DamperRows' copy is behind).
enum Flag { kLock = 1, kSwitch = 2, kMeasured = 4 };
enum Phase { kPhaseIdle = 0, kPhaseMoving = 1, kPhaseBraking = 2 };

Vector vec(const nb::dict& d, const char* key) {
  const auto a = nb::cast<Array1>(d[key]);
  return Eigen::Map<const Vector>(a.data(), static_cast<long>(a.shape(0)));
}
// vec() of a length the kernel relies on: a wrong size raises ValueError in Python
// (std::invalid_argument) instead of reading past the array.
Vector vec_n(const nb::dict& d, const char* key, long n) {
  const auto a = nb::cast<Array1>(d[key]);
  if (static_cast<long>(a.shape(0)) != n)
    throw std::invalid_argument(std::string("control kernel: ") + key + " must have length " +
                                std::to_string(n) + ", got " + std::to_string(a.shape(0)));
  return Eigen::Map<const Vector>(a.data(), n);
}
void check_length(size_t got, long n, const char* what) {
  if (got != static_cast<size_t>(n))
    throw std::invalid_argument(std::string("control kernel: ") + what + " must have length " +
                                std::to_string(n) + ", got " + std::to_string(got));
}
// Indices the kernel uses to address points or sections: each in [0, end).
void check_indices(const std::vector<int>& v, int end, const char* what) {
  for (int k : v)
    if (k < 0 || k >= end)
      throw std::invalid_argument(std::string("control kernel: ") + what + " index " +
                                  std::to_string(k) + " out of range");
}
double num(const nb::dict& d, const char* key) { return nb::cast<double>(d[key]); }
std::vector<int> ints(const nb::dict& d, const char* key) {
  return nb::cast<std::vector<int>>(d[key]);
}

// κ = sqrt(λ_max / λ_min) of a symmetric 3 x 3 M (boomplan.control.caps.condition_number).
double condition_number(const Eigen::Matrix3d& M) {
  const double a = M(0, 0), b = M(1, 1), c = M(2, 2), d = M(0, 1), e = M(1, 2), f = M(0, 2);
  const double p1 = d * d + e * e + f * f;
  const double q = (a + b + c) / 3.0;
  const double p2 = (a - q) * (a - q) + (b - q) * (b - q) + (c - q) * (c - q) + 2.0 * p1;
  if (p2 <= 1e-300) return 1.0;
  const double p = std::sqrt(p2 / 6.0);
  const double a_ = (a - q) / p, b_ = (b - q) / p, c_ = (c - q) / p;
  const double d_ = d / p, e_ = e / p, f_ = f / p;
  const double r =
      0.5 * (a_ * (b_ * c_ - e_ * e_) - d_ * (d_ * c_ - e_ * f_) + f_ * (d_ * e_ - b_ * f_));
  const double phi = std::acos(std::max(-1.0, std::min(1.0, r))) / 3.0;
  const double largest = q + 2.0 * p * std::cos(phi);
  const double smallest = q + 2.0 * p * std::cos(phi + 2.0 * M_PI / 3.0);
  if (smallest <= largest * 1e-300 || smallest <= 0.0) return INFINITY;
  return std::sqrt(largest / smallest);
}

// The bounds of the direction locks and the held and pending joints of a move
// (TipController._lock_masks(wake)).
struct Masks {
  Vector dir_lo, dir_hi, c_held, c_pending, budget_row, v_hi, v_lo, held, pending;  // 0/1
  bool any_held = true, any_pending = false;
};

// The rules of the current move (MoveRules, and its masks without and with the dormant
// joints woken).
struct Rules {
  Masks base, wake;
  Vector working, watch_lock;  // 0/1
  Vector switched_on, boundary, span, decelerating, watch_at, watch_sign;
  bool any_dormant = false, any_decelerating = false;
  double ramp_end = 0.0;
  bool loaded = false;
};

// The last obstacle measurement (DamperRows): what its reuse rule needs.
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A section–obstacle pair within the band (boomplan.obstacles.Proximity).
struct Pair {
  int section = 0, obstacle = 0;
  double distance = 0.0;
  Eigen::Vector3d point, normal;
};

struct Rows {
  Vector q_ref, h, points_ref, distance_ref, covered;  // points (S+1) x 3, distances S x O
  RowMatrix G;  // max_rows x n, of which the first k rows are in use (h likewise)
  int k = 0;
  std::vector<Pair> pairs;  // of the kernel's own measurements (for the copy back)
  std::vector<int> watch, sections;
  double room_others = -INFINITY;
  int obstacles = 0;
  bool loaded = false;
};

class ControlKernel {
 public:
  ControlKernel(const std::vector<int>& parents, const std::vector<int>& kinds, const Array2& axes,
                const Array2& placements, const Array1& lower, const Array1& upper,
                int tip_parent, const Array2& tip_placement, const nb::dict& c)
      : tip_(boomplan_kernel::build_chain(model_, parents, kinds, axes, placements, lower, upper,
                                          tip_parent, tip_placement, "control kernel")),
        data_(model_),
        n_(model_.nv) {
    lower_ = Eigen::Map<const Vector>(lower.data(), n_);
    upper_ = Eigen::Map<const Vector>(upper.data(), n_);
    setup_constants(c);
    J6_.setZero(6, n_);
    J_.setZero(3, n_);
    lo_.setZero(n_);
    hi_.setZero(n_);
    w_.setZero(n_);
    q_.setZero(n_);
    step_.setZero(n_);
    xs_.setZero(n_ + 1);
    shift_.setZero(n_);
    const auto sections = static_cast<long>(section_joints_.size());
    ends_.setZero(sections + 1);
    motion_.setZero(sections);
    points_.setZero(3 * (sections + 1));
    rows_.G.setZero(m_rows_, n_);
    rows_.h.setZero(m_rows_);
    pairs_.reserve(static_cast<size_t>(sections) * 8);
    keep_.reserve(static_cast<size_t>(sections) * 8);
    with_rows_.reserve(static_cast<size_t>(sections));
    const int nv = n_ + 1, nrows = 4 + m_rows_;
    H_.assign(static_cast<size_t>(nv * nv), 0.0);
    f_.assign(static_cast<size_t>(nv), 0.0);
    A_.assign(static_cast<size_t>(nrows * nv), 0.0);
    bupper_.assign(static_cast<size_t>(nv + nrows), kDaqpInfinity);
    blower_.assign(static_cast<size_t>(nv + nrows), -kDaqpInfinity);
    sense_.assign(static_cast<size_t>(nv + nrows), 0);
    x_.assign(static_cast<size_t>(nv), 0.0);
    lam_.assign(static_cast<size_t>(nv + nrows), 0.0);
    H_[static_cast<size_t>(n_ * nv + n_)] = scale_curvature_;
    blower_[static_cast<size_t>(n_)] = 0.0;  // s >= 0
    for (int r = 0; r < 3; ++r) bupper_[nv + r] = blower_[nv + r] = 0.0;
  }
  ~ControlKernel() { reset(); }
  ControlKernel(const ControlKernel&) = delete;
  ControlKernel& operator=(const ControlKernel&) = delete;

  // The Python buffers the results go to: q, q̇, acceleration, tip velocity (new each
  // cycle's values), the target, J (3 x n), lo, hi, the rules' weights.
  void bind(Out1 q, Out1 qd, Out1 acc, Out1 tip, Out1 target, Out2 J, Out1 lo, Out1 hi,
            Out1 weights, Out1 reason) {
    // Every size first: a refused bind keeps the buffers bound before.
    check_length(reason.shape(0), n_ + 2 + m_rows_, "reason buffer");
    for (const auto& [a, what] : {std::pair<const Out1*, const char*>{&q, "q buffer"},
                                  {&qd, "qd buffer"}, {&acc, "acceleration buffer"},
                                  {&lo, "lo buffer"}, {&hi, "hi buffer"},
                                  {&weights, "weights buffer"}})
      check_length(a->shape(0), n_, what);
    check_length(tip.shape(0), 3, "tip buffer");
    check_length(target.shape(0), 3, "target buffer");
    check_length(J.shape(0), 3, "J buffer rows");
    check_length(J.shape(1), n_, "J buffer columns");
    out_reason_ = reason;
    out_q_ = q;
    out_qd_ = qd;
    out_acc_ = acc;
    out_tip_ = tip;
    out_target_ = target;
    out_J_ = J;
    out_lo_ = lo;
    out_hi_ = hi;
    out_w_ = weights;
    bound_ = true;
  }

  // The current move's rules (after any change of MoveRules.version).
  void load_rules(const nb::dict& d) {
    Rules r;  // built aside: a refused load keeps the rules loaded before
    const long n = n_;
    load_masks(nb::cast<nb::dict>(d["base"]), r.base, n);
    load_masks(nb::cast<nb::dict>(d["wake"]), r.wake, n);
    r.working = vec_n(d, "working", n);
    r.watch_lock = vec_n(d, "watch_lock", n);
    r.switched_on = vec_n(d, "switched_on", n);
    r.boundary = vec_n(d, "boundary", n);
    r.span = vec_n(d, "span", n);
    r.decelerating = vec_n(d, "decelerating", n);
    r.watch_at = vec_n(d, "watch_at", n);
    r.watch_sign = vec_n(d, "watch_sign", n);
    r.any_dormant = num(d, "any_dormant") != 0.0;
    r.any_decelerating = r.decelerating.any();
    r.ramp_end = num(d, "ramp_end");
    r.loaded = true;
    rules_ = std::move(r);
  }

  static void load_masks(const nb::dict& d, Masks& m, long n) {
    m.dir_lo = vec_n(d, "dir_lo", n);
    m.dir_hi = vec_n(d, "dir_hi", n);
    m.held = vec_n(d, "held", n);
    m.pending = vec_n(d, "pending", n);
    m.c_held = vec_n(d, "c_held", n);
    m.c_pending = vec_n(d, "c_pending", n);
    m.budget_row = vec_n(d, "budget_row", n);
    m.v_hi = vec_n(d, "v_hi", n);
    m.v_lo = vec_n(d, "v_lo", n);
    m.any_held = num(d, "any_held") != 0.0;
    m.any_pending = num(d, "any_pending") != 0.0;
  }

  // The last obstacle measurement of DamperRows (after each of its _measure calls).
  void load_rows(const nb::dict& d) {
    const long sections = static_cast<long>(section_joints_.size());
    const int obstacles = static_cast<int>(num(d, "obstacles"));
    if (obstacles < 0 || (can_measure_ && obstacles != static_cast<int>(shapes_.size())))
      throw std::invalid_argument("control kernel: obstacles must be " +
                                  std::to_string(shapes_.size()) + ", got " +
                                  std::to_string(obstacles));
    const Vector q_ref = vec_n(d, "q_ref", n_);
    const Vector h = vec(d, "h");
    const auto G = nb::cast<Array2>(d["G"]);
    const auto k = static_cast<long>(G.shape(0));
    if (G.shape(1) != static_cast<size_t>(n_) || k != h.size() || k > m_rows_)
      throw std::invalid_argument("control kernel: row shapes");
    const Vector points_ref = vec_n(d, "points_ref", 3 * (sections + 1));
    const Vector distance_ref = vec_n(d, "distance_ref", sections * obstacles);
    const Vector covered = vec_n(d, "covered", sections * obstacles);
    const std::vector<int> watch = ints(d, "watch"), with_rows = ints(d, "sections");
    check_indices(watch, static_cast<int>(sections) + 1, "watch");
    check_indices(with_rows, static_cast<int>(sections), "sections");
    const double room_others = num(d, "room_others");
    // Every size checked: only now is the measurement replaced.
    Rows& r = rows_;
    r.q_ref = q_ref;
    r.G.topRows(k) = Eigen::Map<const RowMatrix>(G.data(), k, n_);
    r.h.head(k) = h;
    r.k = static_cast<int>(k);
    r.points_ref = points_ref;
    r.distance_ref = distance_ref;
    r.covered = covered;
    r.watch = watch;
    r.sections = with_rows;
    r.room_others = room_others;
    r.obstacles = obstacles;
    r.pairs.clear();
    r.loaded = true;
  }

  // One cycle (TipController.step after its input check): (status, s, κ, share, flags,
  // flow). Status kFallback: nothing was changed and the Python path runs the cycle.
  std::tuple<int, double, double, double, int, double> cycle(const Array1& v_in,
                                                             const Array1& q_in,
                                                             const Array1& qd_in,
                                                             const Array1& move_dir,
                                                             const Array1& brake, double s,
                                                             double t, double kappa, int phase) {
    measured_now_ = false;
    const auto fallback = [this] {
      return std::make_tuple(static_cast<int>(kFallback), 0.0, 0.0, 0.0,
                             measured_now_ ? static_cast<int>(kMeasured) : 0, 0.0);
    };
    check_length(v_in.shape(0), 3, "command v");
    check_length(move_dir.shape(0), 3, "move direction");
    check_length(brake.shape(0), 3, "brake line");
    check_length(q_in.shape(0), n_, "q");
    check_length(qd_in.shape(0), n_, "qd");
    if (!bound_ || !rules_.loaded) return fallback();
    const Eigen::Map<const Vector> q(q_in.data(), n_), qd(qd_in.data(), n_);
    const Eigen::Map<const Eigen::Vector3d> v(v_in.data()), dir(move_dir.data());
    const double speed = std::sqrt(v.dot(v));
    bool at_rest = true;
    for (int i = 0; i < n_; ++i) at_rest = at_rest && std::abs(qd[i]) <= a_dt_[i] * (1.0 + 1e-9);
    // TipController._advance_phase: any change of phase is the Python path's.
    if (phase == kPhaseMoving) {
      if (speed <= deadband_ || v.dot(dir) < speed * cos_tolerance_) return fallback();
    } else if (phase == kPhaseBraking) {
      if (at_rest) return fallback();
    } else if (speed > deadband_ && at_rest) {
      return fallback();
    }
    kinematics(q);
    const bool moving = phase == kPhaseMoving;
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
    if (moving) target = dir * v.dot(dir);
    Vector& step = step_;
    step.setZero();
    int status = kIdle;
    double s_new = 0.0, share = 0.0;
    if (phase != kPhaseIdle) {
      const Masks* masks = &rules_.base;
      bounds(q, qd, *masks);
      double budget = 0.0;
      if (!budget_and_rows(q, budget, *masks, true)) return fallback();
      const Eigen::Map<const Eigen::Vector3d> brake_line(brake.data());
      const Eigen::Vector3d line = moving ? target : Eigen::Vector3d(brake_line);
      const double s_hi = moving ? scale_limit(target, s, kappa) : 1.0;
      weights(t, q);
      if (solve(line, s_hi, moving) != kSolved) return fallback();
      Vector& x = xs_;
      x = Eigen::Map<const Vector>(x_.data(), n_ + 1);
      if (moving && rules_.any_dormant && !(x[n_] >= s_hi - 1e-9)) {
        // TipController._wake_dormant: again with the dormant joints free, kept if it
        // reaches a larger s; else the bounds of the first solve again.
        bounds(q, qd, rules_.wake);
        double woken_budget = 0.0;
        budget_and_rows(q, woken_budget, rules_.wake, false);
        const int woken = solve(line, s_hi, true);
        if (woken == kDoubtful) return fallback();
        if (woken == kSolved && x_[static_cast<size_t>(n_)] > x[n_] + 1e-9) {
          x = Eigen::Map<const Vector>(x_.data(), n_ + 1);
          masks = &rules_.wake;
          budget = woken_budget;
        } else {
          bounds(q, qd, *masks);
          budget_and_rows(q, budget, *masks, false);
        }
      }
      step = x.head(n_);
      s_new = x[n_];
      last_masks_ = masks;
      last_budget_ = budget;
      last_s_hi_ = s_hi;
      if (!moving) {
        status = kBraking;
      } else if (s_new >= 1.0 - 1e-9) {
        // TipController._deadband_status
        const Eigen::Vector3d across = v - target;
        share = std::sqrt(across.dot(across) / v.dot(v));
        status = share <= tracking_tolerance_ ? kTracking : kDeadband;
      } else {
        status = kLimited;  // the reason's facts for TipController._reason_words
        share = cap_target_;
        reason(step, qd, s_new, s_hi, *masks, budget);
      }
      if (moving) kappa = kappa_new_;
      if (adaptive_)  // MoveRules.update_weights writes rules.weights in place
        for (int i = 0; i < n_; ++i) out_w_.data()[i] = w_[i];
    }
    const int flags = finish(q, qd, step, target, moving) | (measured_now_ ? kMeasured : 0);
    return std::make_tuple(status, s_new, kappa, share, flags, c_.dot(step.cwiseAbs()));
  }

  // The last cycle's constraints (white box, for tests): lo, hi, s_hi, the budget row and
  // its bound, G and h of the obstacle rows in use.
  std::tuple<Vector, Vector, double, Vector, double, RowMatrix, Vector> constraints() const {
    const int nv = n_ + 1;
    RowMatrix G(k_rows_, n_);
    Vector h(k_rows_);
    for (int row = 0; row < k_rows_; ++row) {
      for (int i = 0; i < n_; ++i) G(row, i) = A_[static_cast<size_t>((4 + row) * nv + i)];
      h[row] = bupper_[static_cast<size_t>(nv + 4 + row)];
    }
    const Vector row = last_masks_ != nullptr ? last_masks_->budget_row : Vector::Zero(n_);
    return {lo_, hi_, last_s_hi_, row, last_budget_, G, h};
  }

  // The sections, obstacles and distances of the rows' pairs (of the kernel's own last
  // measurement): what a limited cycle's reason names.
  std::tuple<std::vector<int>, std::vector<int>, std::vector<double>> pair_facts() const {
    std::vector<int> sections, obstacles;
    std::vector<double> distances;
    for (const Pair& p : rows_.pairs) {
      sections.push_back(p.section);
      obstacles.push_back(p.obstacle);
      distances.push_back(p.distance);
    }
    return {sections, obstacles, distances};
  }

  // The kernel's last obstacle measurement, for DamperRows: q_ref, end points, distances,
  // covered pairs, sections, watched points, room of the others, G, h, and the pairs
  // (sections, obstacles, distances, witness points, normals).
  std::tuple<Vector, Vector, Vector, Vector, std::vector<int>, std::vector<int>, double,
             RowMatrix, Vector, std::vector<int>, std::vector<int>, Vector, RowMatrix, RowMatrix>
  rows_state() const {
    const Rows& r = rows_;
    const auto k = static_cast<long>(r.pairs.size());
    std::vector<int> sections(static_cast<size_t>(k)), obstacles(static_cast<size_t>(k));
    Vector distances(k);
    RowMatrix points(k, 3), normals(k, 3);
    for (long i = 0; i < k; ++i) {
      const Pair& p = r.pairs[static_cast<size_t>(i)];
      sections[static_cast<size_t>(i)] = p.section;
      obstacles[static_cast<size_t>(i)] = p.obstacle;
      distances[i] = p.distance;
      points.row(i) = p.point.transpose();
      normals.row(i) = p.normal.transpose();
    }
    return {r.q_ref,  r.points_ref, r.distance_ref, r.covered, r.sections, r.watch,
            r.room_others, r.G.topRows(r.k), r.h.head(r.k), sections, obstacles, distances,
            points, normals};
  }

 private:
  void setup_constants(const nb::dict& c) {
    dt_ = num(c, "dt");
    v_max_ = vec(c, "v_max");
    a_dt_ = vec(c, "a_dt");
    free_lo_ = vec(c, "free_lo");
    free_hi_ = vec(c, "free_hi");
    c_ = vec(c, "cylinder_flows");
    pump_flow_ = num(c, "pump_flow");
    deadband_ = num(c, "deadband");
    cos_tolerance_ = num(c, "cos_tolerance");
    tracking_tolerance_ = num(c, "tracking_tolerance");
    has_cap_ = num(c, "has_cap") != 0.0;
    cap_single_ = num(c, "cap_single");
    cap_combined_ = num(c, "cap_combined");
    cap_slew_ = num(c, "cap_slew");
    slew_ = static_cast<int>(num(c, "slew"));
    has_singularity_ = num(c, "has_singularity") != 0.0;
    sing_lower_ = num(c, "singularity_lower");
    sing_upper_ = num(c, "singularity_upper");
    cap_deceleration_ = num(c, "cap_deceleration");
    adaptive_ = num(c, "adaptive") != 0.0;
    T_ = vec(c, "T");
    ramp_time_ = num(c, "ramp_time");
    on_boundary_ = num(c, "on_boundary");
    lock_speed_ = num(c, "lock_speed");
    max_weight_ = num(c, "max_weight");
    active_ = num(c, "active");
    scale_price_ = num(c, "scale_price");
    scale_curvature_ = num(c, "scale_curvature");
    bound_slack_ = num(c, "bound_slack");
    primal_tol_ = num(c, "primal_tol");
    has_field_ = num(c, "has_field") != 0.0;
    m_rows_ = static_cast<int>(num(c, "m_rows"));
    row_scale_ = num(c, "row_scale");
    reuse_motion_ = num(c, "reuse_motion");
    within_ = num(c, "within");
    radius_ = num(c, "radius");
    lever_ = vec(c, "lever");
    section_joints_ = ints(c, "section_joints");
    can_measure_ = has_field_ && num(c, "can_measure") != 0.0;
    if (can_measure_) setup_geometry(c);
    if (v_max_.size() != n_ || a_dt_.size() != n_ || T_.size() != n_ || lever_.size() != n_ ||
        free_lo_.size() != n_ || free_hi_.size() != n_ || c_.size() != n_)
      throw std::invalid_argument("control kernel: constant shapes");
    for (int j : section_joints_)  // joint ids of Pinocchio's oMi (0: the universe)
      if (j < 0 || j > n_) throw std::invalid_argument("control kernel: section joint out of range");
  }

  void kinematics(const Eigen::Map<const Vector>& q) {
    q_ = q;  // a VectorXd: libpinocchio_default's instantiation serves it
    pinocchio::computeJointJacobians(model_, data_, q_);
    pinocchio::updateFramePlacement(model_, data_, tip_);
    J6_.setZero();
    pinocchio::getFrameJacobian(model_, data_, tip_, pinocchio::LOCAL_WORLD_ALIGNED, J6_);
    J_ = J6_.topRows<3>();
  }

  // TipController._bounds(accelerate=True, wake), into lo_, hi_.
  void bounds(const Eigen::Map<const Vector>& q, const Eigen::Map<const Vector>& qd,
              const Masks& r) {
    bool free = true;
    for (int i = 0; i < n_; ++i) free = free && q[i] > free_lo_[i] && q[i] < free_hi_[i];
    for (int i = 0; i < n_; ++i) {
      double lo, hi;
      if (free) {
        hi = std::min(qd[i] + a_dt_[i], r.v_hi[i]);
        lo = std::max(qd[i] - a_dt_[i], r.v_lo[i]);
      } else {
        hi = std::min(v_max_[i], viable(upper_[i] - q[i], a_dt_[i]));
        lo = std::max(-v_max_[i], -viable(q[i] - lower_[i], a_dt_[i]));
        hi = std::min(hi, qd[i] + a_dt_[i]);
        lo = std::max(lo, qd[i] - a_dt_[i]);
        lo = std::max(lo, r.dir_lo[i]);
        hi = std::min(hi, r.dir_hi[i]);
      }
      if (r.any_held && r.held[i] != 0.0)
        lo = hi = std::min(std::max(0.0, qd[i] - a_dt_[i]), qd[i] + a_dt_[i]);
      lo_[i] = lo;
      hi_[i] = hi;
    }
    if (has_cap_ && slew_ >= 0 && r.held[slew_] == 0.0) {
      const double reach = std::sqrt(J_.col(slew_).dot(J_.col(slew_)));
      const double limit = cap_slew_ / std::max(reach, 1e-9);
      hi_[slew_] = std::min(hi_[slew_], std::max(limit, qd[slew_] - a_dt_[slew_]));
      lo_[slew_] = std::max(lo_[slew_], std::min(-limit, qd[slew_] + a_dt_[slew_]));
    }
    for (int i = 0; i < n_; ++i) lo_[i] = std::min(lo_[i], hi_[i]);
  }

  // boomplan.control.limits.viable_speed for one joint.
  double viable(double room, double a_dt) const {
    double out = std::max(room, 0.0);
    const double k = std::floor((std::sqrt(1.0 + 8.0 * out / (a_dt * dt_)) - 1.0) / 2.0);
    out /= dt_ * (k + 1.0);
    out += a_dt * k / 2.0;
    return out;
  }

  // TipController._rows_and_budget(fresh=True): the budget's bound (pending joints' largest
  // flow set aside, their bounds scaled) and the damper rows into the task QP; false when
  // the obstacle rows need a fresh measurement.
  // fresh=false: this cycle's rows are in place already (a second solve).
  bool budget_and_rows(const Eigen::Map<const Vector>& q, double& budget, const Masks& r,
                       bool fresh) {
    double held_flow = 0.0;
    if (r.any_held) held_flow = r.c_held.dot(lo_.cwiseAbs());
    if (r.any_pending) {
      double floor = 0.0, want = 0.0;
      bool open = true;
      for (int i = 0; i < n_; ++i) {
        floor += std::min(r.budget_row[i] * lo_[i], r.budget_row[i] * hi_[i]);
        want += r.c_pending[i] * std::max(std::abs(lo_[i]), std::abs(hi_[i]));
        if (r.pending[i] != 0.0) open = open && lo_[i] <= 0.0 && hi_[i] >= 0.0;
      }
      const double spare = std::max(0.0, pump_flow_ - held_flow - floor);
      if (want > spare && open) {
        const double f = spare / want;
        for (int i = 0; i < n_; ++i)
          if (r.pending[i] != 0.0) {
            lo_[i] *= f;
            hi_[i] *= f;
          }
        want = spare;
      }
      held_flow += want;
    }
    budget = std::min(pump_flow_ - held_flow, 1e30);
    const int nv = n_ + 1;
    for (int i = 0; i < n_; ++i) A_[static_cast<size_t>(3 * nv + i)] = r.budget_row[i];
    bupper_[static_cast<size_t>(nv + 3)] = budget;
    if (!fresh) return true;
    int k = 0;
    if (has_field_) {
      if (!reusable(q)) {
        if (!can_measure_ || !rows_.loaded) return false;
        measure(q);
        measured_now_ = true;
      }
      const Vector& shift = shift_ = q - rows_.q_ref;
      k = rows_.k;
      for (int row = 0; row < k; ++row) {
        for (int i = 0; i < n_; ++i)
          A_[static_cast<size_t>((4 + row) * nv + i)] = rows_.G(row, i);
        const double h = rows_.h[row] - rows_.G.row(row).dot(shift);
        bupper_[static_cast<size_t>(nv + 4 + row)] = h * row_scale_;
      }
    }
    k_rows_ = k;
    for (int row = k; row < m_rows_; ++row) {
      for (int i = 0; i < n_; ++i) A_[static_cast<size_t>((4 + row) * nv + i)] = 0.0;
      bupper_[static_cast<size_t>(nv + 4 + row)] = kDaqpInfinity;
    }
    return true;
  }

  // DamperRows.rows's reuse rule (everything before _measure): true when the last
  // measurement's rows, shifted to q, are this cycle's.
  bool reusable(const Eigen::Map<const Vector>& q) {
    const Rows& r = rows_;
    if (!r.loaded) return false;
    const Vector& shift = shift_ = q - r.q_ref;
    const double rough = shift.cwiseAbs().dot(lever_);
    const double rotation = shift.cwiseAbs().sum();
    const int sections = static_cast<int>(section_joints_.size());
    auto point = [&](int k) -> Eigen::Vector3d {
      return k == sections ? Eigen::Vector3d(data_.oMf[tip_].translation())
                           : Eigen::Vector3d(data_.oMi[section_joints_[k]].translation());
    };
    if (rough < r.room_others) {
      if (rough <= reuse_motion_) return true;
      double moved = 0.0;
      for (int k : r.watch) {
        const Eigen::Vector3d d = point(k) - r.points_ref.segment<3>(3 * k);
        moved = std::max(moved, d.dot(d));
      }
      if (std::sqrt(moved) + radius_ * rotation <= reuse_motion_) return true;
    }
    // _section_motion, then the rows' sections and _others_clear.
    Vector &ends = ends_, &motion = motion_;
    for (int k = 0; k <= sections; ++k) {
      const Eigen::Vector3d d = point(k) - r.points_ref.segment<3>(3 * k);
      ends[k] = std::sqrt(d.dot(d));
    }
    for (int k = 0; k < sections; ++k) motion[k] = std::max(ends[k], ends[k + 1]) + radius_ * rotation;
    double moved = 0.0;
    for (int k : r.sections) moved = std::max(moved, motion[k]);
    if (!(moved <= reuse_motion_)) return false;
    for (int k = 0; k < sections; ++k)
      for (int j = 0; j < r.obstacles; ++j) {
        const int at = k * r.obstacles + j;
        if (r.covered[at] == 0.0 && !(r.distance_ref[at] - motion[k] > within_)) return false;
      }
    return true;
  }

  // The capsules of the sections and the obstacles' coal shapes (DamperRows.__init__).
  void setup_geometry(const nb::dict& c) {
    const long sections = static_cast<long>(section_joints_.size());
    const Vector radius = vec_n(c, "capsule_radius", sections);
    const Vector length = vec_n(c, "capsule_length", sections);
    for (long k = 0; k < radius.size(); ++k) capsules_.emplace_back(radius[k], length[k]);
    placements_.assign(static_cast<size_t>(radius.size()), coal::Transform3s());
    const std::vector<int> kinds = ints(c, "obstacle_kinds");
    const auto O = static_cast<long>(kinds.size());
    const Vector params = vec_n(c, "obstacle_params", 4 * O);
    const Vector R = vec_n(c, "obstacle_rotation", 9 * O);
    const Vector t = vec_n(c, "obstacle_translation", 3 * O);
    for (size_t j = 0; j < kinds.size(); ++j) {
      const double* p = params.data() + 4 * j;
      if (kinds[j] == 0)
        shapes_.push_back(std::make_shared<coal::Box>(p[0], p[1], p[2]));
      else if (kinds[j] == 1)
        shapes_.push_back(std::make_shared<coal::Capsule>(p[0], p[1]));
      else
        shapes_.push_back(std::make_shared<coal::Halfspace>(coal::Vec3s(p[0], p[1], p[2]), p[3]));
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rotation(R.data() + 9 * j);
      where_.emplace_back(coal::Matrix3s(rotation), coal::Vec3s(t.segment<3>(3 * static_cast<long>(j))));
    }
    safe_distance_ = num(c, "safe_distance");
    max_rows_ = static_cast<int>(num(c, "max_rows"));
    carried_ = vec_n(c, "carried", sections * n_);
  }

  Eigen::Vector3d section_point(int k) const {
    return k == static_cast<int>(section_joints_.size())
               ? Eigen::Vector3d(data_.oMf[tip_].translation())
               : Eigen::Vector3d(data_.oMi[section_joints_[k]].translation());
  }

  // DamperRows._measure (not the first): coal for every pair that can be within the band.
  void measure(const Eigen::Map<const Vector>& q) {
    Rows& r = rows_;
    const int sections = static_cast<int>(section_joints_.size()), O = r.obstacles;
    Vector &points = points_, &ends = ends_;
    for (int k = 0; k <= sections; ++k) {
      points.segment<3>(3 * k) = section_point(k);
      const Eigen::Vector3d d = points.segment<3>(3 * k) - r.points_ref.segment<3>(3 * k);
      ends[k] = std::sqrt(d.dot(d));
    }
    shift_ = q - r.q_ref;
    const double rotation = shift_.cwiseAbs().sum();
    std::vector<Pair>& pairs = pairs_;
    pairs.clear();
    const Eigen::Vector3d z(0.0, 0.0, 1.0);
    for (int k = 0; k < sections; ++k) {
      const double motion = std::max(ends[k], ends[k + 1]) + radius_ * rotation;
      const Eigen::Vector3d a = points.segment<3>(3 * k), b = points.segment<3>(3 * k + 3);
      bool placed = false;
      for (int j = 0; j < O; ++j) {
        double& reference = r.distance_ref[k * O + j];
        const double lower = reference - motion;
        if (lower > within_) {
          reference = lower;  // still a valid lower bound
          continue;
        }
        coal::Transform3s& placement = placements_[static_cast<size_t>(k)];
        if (!placed) {
          placement.setRotation(Eigen::Quaterniond::FromTwoVectors(z, b - a).toRotationMatrix());
          placement.setTranslation((a + b) * 0.5);
          placed = true;
        }
        result_.clear();
        const double distance = coal::distance(&capsules_[static_cast<size_t>(k)], placement,
                                               shapes_[static_cast<size_t>(j)].get(),
                                               where_[static_cast<size_t>(j)], request_, result_);
        reference = distance;
        if (distance <= within_)
          pairs.push_back(Pair{k, j, distance, result_.nearest_points[0], result_.normal});
      }
    }
    r.q_ref = q;
    r.points_ref = points;
    r.covered.setZero(static_cast<long>(sections) * O);
    std::vector<int>& with_rows = with_rows_;
    with_rows.clear();
    for (const Pair& p : pairs) {
      r.covered[p.section * O + p.obstacle] = 1.0;
      with_rows.push_back(p.section);
    }
    std::sort(with_rows.begin(), with_rows.end());
    with_rows.erase(std::unique(with_rows.begin(), with_rows.end()), with_rows.end());
    r.sections = with_rows;
    r.watch.clear();
    for (int k : with_rows) {
      r.watch.push_back(k);
      r.watch.push_back(k + 1);
    }
    std::sort(r.watch.begin(), r.watch.end());
    r.watch.erase(std::unique(r.watch.begin(), r.watch.end()), r.watch.end());
    double others = INFINITY;
    for (long at = 0; at < r.distance_ref.size(); ++at)
      if (r.covered[at] == 0.0) others = std::min(others, r.distance_ref[at]);
    r.room_others = others - within_;
    linearise(pairs);
  }

  // DamperRows._linearise and _distinct: G, h of the pairs, tightest first.
  void linearise(const std::vector<Pair>& pairs) {
    Rows& r = rows_;
    std::vector<Pair>& keep = keep_;
    keep.clear();
    for (const Pair& p : pairs) {
      bool repeat = false;
      for (const Pair& o : keep)
        repeat = repeat || (o.obstacle == p.obstacle &&
                            (o.point - p.point).cwiseAbs().maxCoeff() < 1e-3 &&
                            o.normal.dot(p.normal) > 1.0 - 1e-6);
      if (!repeat) keep.push_back(p);
    }
    if (static_cast<int>(keep.size()) > max_rows_) {
      std::stable_sort(keep.begin(), keep.end(),
                       [](const Pair& x, const Pair& y) { return x.distance < y.distance; });
      keep.resize(static_cast<size_t>(max_rows_));
    }
    const auto k = static_cast<long>(keep.size());
    r.k = static_cast<int>(k);
    const auto& J = data_.J;
    for (long row = 0; row < k; ++row) {
      const Pair& p = keep[static_cast<size_t>(row)];
      const Eigen::Vector3d m = p.point.cross(p.normal);
      for (int i = 0; i < n_; ++i) {
        const double linear = p.normal[0] * J(0, i) + p.normal[1] * J(1, i) + p.normal[2] * J(2, i);
        const double angular = m[0] * J(3, i) + m[1] * J(4, i) + m[2] * J(5, i);
        r.G(row, i) = carried_[p.section * n_ + i] != 0.0 ? 0.0 : linear + angular;
      }
      r.h[row] = p.distance - safe_distance_;
    }
    r.pairs = keep;
  }

  // TipController._reason_codes into the bound buffer: per joint 0 (no bound active),
  // 1 speed, 2 acceleration, 3 direction, 4 position limit; then the speed cap, the pump
  // flow, and each obstacle row (1: active).
  void reason(const Vector& qd, const Eigen::Map<const Vector>& qd_prev, double s, double s_hi,
              const Masks& m, double budget) {
    double* out = out_reason_.data();
    for (int i = 0; i < n_; ++i) {
      out[i] = 0.0;
      if (m.held[i] != 0.0) continue;
      const double tol = active_ * (1.0 + v_max_[i]);
      const bool at_hi = qd[i] >= hi_[i] - tol, at_lo = qd[i] <= lo_[i] + tol;
      if (!(at_hi || at_lo)) continue;
      const double bound = at_hi ? hi_[i] : lo_[i];
      const double step = qd_prev[i] + (at_hi ? a_dt_[i] : -a_dt_[i]);
      if (std::abs(bound) >= v_max_[i] - tol)
        out[i] = 1.0;
      else if (std::abs(bound - step) <= tol)
        out[i] = 2.0;
      else if (std::abs(bound) <= tol)
        out[i] = 3.0;
      else
        out[i] = 4.0;
    }
    out[n_] = s >= s_hi - active_ && s_hi < 1.0 ? 1.0 : 0.0;
    out[n_ + 1] = m.budget_row.dot(qd) >= budget * (1 - 1e-7) ? 1.0 : 0.0;
    const int nv = n_ + 1;
    for (int row = 0; row < m_rows_; ++row) {
      double g = 0.0;
      for (int i = 0; i < n_; ++i) g += A_[static_cast<size_t>((4 + row) * nv + i)] * qd[i];
      const double h = bupper_[static_cast<size_t>(nv + 4 + row)];
      out[n_ + 2 + row] = row < k_rows_ && g >= h - 1e-7 * (1.0 + std::abs(h)) ? 1.0 : 0.0;
    }
  }

  // TipController._scale_limit: s_hi of a move (tip-speed cap, singularity slow-down).
  double scale_limit(const Eigen::Vector3d& u, double s, double kappa) {
    const double speed = std::sqrt(u.dot(u));
    double target = 1.0;
    if (has_cap_) {
      int moving = 0;
      for (int i = 0; i < n_; ++i) moving += rules_.base.held[i] == 0.0 ? 1 : 0;
      const double limit = moving <= 1 ? cap_single_ : cap_combined_;
      target = std::min(target, limit / speed);
    }
    kappa_new_ = kappa;
    if (has_singularity_) {
      Eigen::Matrix3d gram = Eigen::Matrix3d::Zero();
      for (int i = 0; i < n_; ++i)
        if (rules_.working[i] != 0.0) gram += J_.col(i) * J_.col(i).transpose();
      const double k = condition_number(gram);
      double factor = 1.0;
      if (k > kappa && k > sing_lower_)
        factor = k >= sing_upper_ ? 0.0 : (sing_upper_ - k) / (sing_upper_ - sing_lower_);
      target = std::min(target, factor);
      kappa_new_ = k;
    }
    cap_target_ = target;
    const double floor = s - cap_deceleration_ * dt_ / speed;
    return std::min(1.0, std::max({target, floor, 0.0}));
  }

  // MoveRules.update_weights, into w_.
  void weights(double t, const Eigen::Map<const Vector>& q) {
    const Rules& r = rules_;
    if (!adaptive_) {
      w_ = T_;
      return;
    }
    const bool ramping = t < r.ramp_end || r.any_decelerating;
    for (int i = 0; i < n_; ++i) {
      double S = T_[i];
      if (ramping) {
        const bool on = (t - r.switched_on[i]) < ramp_time_ || r.decelerating[i] != 0.0;
        S = (on ? 1.0 : 0.0) * T_[i] + T_[i];
      }
      double w = std::max(std::abs(r.boundary[i] - q[i]), on_boundary_);
      w = r.span[i] / w;
      w *= S;
      w_[i] = std::min(w, max_weight_);
    }
  }

  // CycleQP.solve_task (task form) and _Workspace.solve, with every answer checked.
  enum Solve { kDoubtful = -1, kNotFound = 0, kSolved = 1 };
  int solve(const Eigen::Vector3d& u, double s_hi, bool maximise) {
    const int nv = n_ + 1;
    for (int i = 0; i < n_; ++i) H_[static_cast<size_t>(i * nv + i)] = w_[i];
    const double price = maximise ? -scale_price_ : scale_price_;
    const bool f_changed = f_[static_cast<size_t>(n_)] != price;
    f_[static_cast<size_t>(n_)] = price;
    for (int r = 0; r < 3; ++r) {
      for (int i = 0; i < n_; ++i) A_[static_cast<size_t>(r * nv + i)] = J_(r, i);
      A_[static_cast<size_t>(r * nv + n_)] = -u[r];
    }
    for (int i = 0; i < n_; ++i) {
      blower_[static_cast<size_t>(i)] = lo_[i];
      bupper_[static_cast<size_t>(i)] = hi_[i];
    }
    bupper_[static_cast<size_t>(n_)] = s_hi;
    // _Workspace.solve: a warm solve that finds nothing is repeated cold once.
    for (int attempt = 0; attempt < 2; ++attempt) {
      const bool warm = work_ != nullptr;
      const int flag = warm ? update(f_changed) : setup();
      if (flag < 0) {
        reset();
        return kDoubtful;
      }
      DAQPResult result{};
      result.x = x_.data();
      result.lam = lam_.data();
      daqp_solve(&result, work_);
      has_solved_ = true;
      if (result.exitflag != 1) {
        reset();  // a failed solve never warm-starts the next one
        if (warm) continue;
        return kNotFound;
      }
      if (!within()) {
        reset();
        return kDoubtful;  // the Python path decides (it checks answers after failures only)
      }
      for (int i = 0; i < nv; ++i)
        x_[i] = std::max(std::min(x_[i], bupper_[static_cast<size_t>(i)]),
                         blower_[static_cast<size_t>(i)]);
      return kSolved;
    }
    return kNotFound;
  }

  // _Workspace._within: x within its bounds and its rows within theirs (BOUND_SLACK).
  bool within() const {
    const int nv = n_ + 1, nrows = 4 + m_rows_;
    for (int i = 0; i < nv; ++i) {
      if (!(x_[i] >= blower_[static_cast<size_t>(i)] - bound_slack_ &&
            x_[i] <= bupper_[static_cast<size_t>(i)] + bound_slack_))
        return false;
    }
    for (int r = 0; r < nrows; ++r) {
      double row = 0.0;
      for (int i = 0; i < nv; ++i) row += A_[static_cast<size_t>(r * nv + i)] * x_[i];
      if (!(row >= blower_[static_cast<size_t>(nv + r)] - bound_slack_ &&
            row <= bupper_[static_cast<size_t>(nv + r)] + bound_slack_))
        return false;
    }
    return true;
  }

  void fill_problem() {
    const int nv = n_ + 1;
    qp_.n = nv;
    qp_.m = nv + 4 + m_rows_;
    qp_.ms = nv;
    qp_.H = H_.data();
    qp_.f = f_.data();
    qp_.A = A_.data();
    qp_.bupper = bupper_.data();
    qp_.blower = blower_.data();
    qp_.break_points = nullptr;
    qp_.nh = 0;
    qp_.problem_type = 0;
  }

  // daqp.Model.setup, then the controller's settings (primal_tol).
  int setup() {
    reset();
    work_ = static_cast<DAQPWorkspace*>(calloc(1, sizeof(DAQPWorkspace)));
    allocate_daqp_settings(work_);
    std::fill(sense_.begin(), sense_.end(), 0);
    for (int r = 0; r < 3; ++r) sense_[static_cast<size_t>(n_ + 1 + r)] = kDaqpEquality;
    fill_problem();
    qp_.sense = sense_.data();
    c_float setup_time = 0.0;
    const int flag = setup_daqp_main(&qp_, work_, &setup_time, 0);
    if (flag < 0) {
      free(work_);  // setup_daqp freed the settings on failure
      work_ = nullptr;
      return flag;
    }
    has_model_ = true;
    has_solved_ = false;
    work_->settings->primal_tol = primal_tol_;
    return flag;
  }

  // daqp.Model.update(H, f if changed, A, bupper, blower): the last working set warm-starts.
  int update(bool f_changed) {
    fill_problem();
    qp_.sense = has_solved_ ? work_->sense : sense_.data();
    int mask = DAQP_UPDATE_Rinv | DAQP_UPDATE_M | DAQP_UPDATE_d | DAQP_UPDATE_sense;
    if (f_changed) mask |= DAQP_UPDATE_v;
    return daqp_update_ldp(mask, work_, &qp_);
  }

  void reset() {
    if (work_ != nullptr) {
      if (has_model_) {
        free_daqp_workspace(work_);
        free_daqp_ldp(work_);
      } else if (work_->settings != nullptr) {
        free(work_->settings);
      }
      free(work_);
      work_ = nullptr;
    }
    has_model_ = has_solved_ = false;
  }

  // TipController._finish without the rules' calls: the results into the bound buffers;
  // the flags say which MoveRules calls the Python side makes.
  int finish(const Eigen::Map<const Vector>& q, const Eigen::Map<const Vector>& qd,
             const Vector& step, const Eigen::Vector3d& target, bool moving) {
    double* q_out = out_q_.data();
    double* qd_out = out_qd_.data();
    double* acc = out_acc_.data();
    const Eigen::Vector3d tip = J_ * step;
    for (int i = 0; i < n_; ++i) {
      q_out[i] = std::max(std::min(q[i] + step[i] * dt_, upper_[i]), lower_[i]);
      qd_out[i] = step[i];
      acc[i] = (step[i] - qd[i]) / dt_;
      out_lo_.data()[i] = lo_[i];
      out_hi_.data()[i] = hi_[i];
    }
    for (int r = 0; r < 3; ++r) {
      out_tip_.data()[r] = tip[r];
      out_target_.data()[r] = target[r];
      for (int i = 0; i < n_; ++i) out_J_.data()[r * n_ + i] = J_(r, i);
    }
    if (!moving) return 0;
    const Rules& r = rules_;
    for (int i = 0; i < n_; ++i)
      if (r.watch_lock[i] != 0.0 && std::abs(step[i]) > lock_speed_) return kLock | kSwitch;
    double margin = -INFINITY;
    for (int i = 0; i < n_; ++i) margin = std::max(margin, (q_out[i] - r.watch_at[i]) * r.watch_sign[i]);
    return margin < 0.0 && !r.any_decelerating ? 0 : kSwitch;
  }

  pinocchio::Model model_;
  pinocchio::FrameIndex tip_;
  pinocchio::Data data_;
  int n_;
  pinocchio::Data::Matrix6x J6_;
  Eigen::MatrixXd J_;
  Vector lower_, upper_, v_max_, a_dt_, free_lo_, free_hi_, c_, T_, lever_;
  Vector lo_, hi_, w_, q_;
  double dt_ = 0.01, pump_flow_ = 0.0, deadband_ = 0.0, cos_tolerance_ = 1.0;
  double tracking_tolerance_ = 0.01, cap_single_ = 0.0, cap_combined_ = 0.0, cap_slew_ = 0.0;
  double sing_lower_ = 0.0, sing_upper_ = 0.0, cap_deceleration_ = 0.0, ramp_time_ = 0.0;
  double on_boundary_ = 0.0, lock_speed_ = 0.0, max_weight_ = 0.0, scale_price_ = 0.0, scale_curvature_ = 0.0;
  double bound_slack_ = 0.0, primal_tol_ = 0.0, row_scale_ = 0.0, reuse_motion_ = 0.0;
  double within_ = 0.0, radius_ = 0.0, kappa_new_ = 0.0;
  bool has_cap_ = false, has_singularity_ = false, adaptive_ = true, has_field_ = false;
  int slew_ = -1, m_rows_ = 0;
  std::vector<int> section_joints_;
  Rules rules_;
  Rows rows_;
  bool can_measure_ = false, measured_now_ = false;
  std::vector<coal::Capsule> capsules_;
  std::vector<coal::Transform3s> placements_, where_;
  std::vector<std::shared_ptr<coal::ShapeBase>> shapes_;
  coal::DistanceRequest request_;
  coal::DistanceResult result_;
  double safe_distance_ = 0.0;
  int max_rows_ = 0;
  Vector carried_;
  Out1 out_reason_;
  // Scratch of the cycle, sized once: a cycle allocates nothing but its result.
  Vector step_, xs_, shift_, ends_, motion_, points_;
  std::vector<Pair> pairs_, keep_;
  std::vector<int> with_rows_;
  const Masks* last_masks_ = nullptr;
  double last_budget_ = 0.0, last_s_hi_ = 1.0;
  int k_rows_ = 0;
  double cap_target_ = 1.0, active_ = 1e-7;
  Out1 out_q_, out_qd_, out_acc_, out_tip_, out_target_, out_lo_, out_hi_, out_w_;
  Out2 out_J_;
  bool bound_ = false;
  std::vector<double> H_, f_, A_, bupper_, blower_, x_, lam_;
  std::vector<int> sense_;
  DAQPWorkspace* work_ = nullptr;
  DAQPProblem qp_{};
  bool has_model_ = false, has_solved_ = false;
};

}  // namespace

NB_MODULE(_control_kernel, m) {
  m.doc() = "boomplan's compiled control step (TipController.step's plain cycle)";
  m.attr("FALLBACK") = static_cast<int>(kFallback);
  m.attr("LOCK") = static_cast<int>(kLock);
  m.attr("SWITCH") = static_cast<int>(kSwitch);
  m.attr("MEASURED") = static_cast<int>(kMeasured);
  nb::class_<ControlKernel>(m, "ControlKernel")
      .def(nb::init<const std::vector<int>&, const std::vector<int>&, const Array2&,
                    const Array2&, const Array1&, const Array1&, int, const Array2&,
                    const nb::dict&>(),
           nb::arg("parents"), nb::arg("kinds"), nb::arg("axes"), nb::arg("placements"),
           nb::arg("lower"), nb::arg("upper"), nb::arg("tip_parent"), nb::arg("tip_placement"),
           nb::arg("constants"))
      .def("bind", &ControlKernel::bind)
      .def("load_rules", &ControlKernel::load_rules)
      .def("load_rows", &ControlKernel::load_rows)
      .def("cycle", &ControlKernel::cycle)
      .def("rows_state", &ControlKernel::rows_state)
      .def("pair_facts", &ControlKernel::pair_facts)
      .def("constraints", &ControlKernel::constraints);
}
