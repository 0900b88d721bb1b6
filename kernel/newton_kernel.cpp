// boomplan's compiled Newton kernel: the per-target Newton loop of
// boomplan.planning.newton.reach_target with the daqp-native QP step, below Python.
//
// For one sub-trajectory target, with the weights W and the constant parts of the
// policy's box bounds fixed (boomplan.methods.paper.WorkingSetPolicy.build_problem),
// it repeats: FK + world-aligned tip Jacobian (Pinocchio's C++ API), the step QP
//     minimise 1/2 dθᵀ W dθ  subject to  J dθ = e,  lb(q) <= dθ <= ub(q)
// solved exactly by DAQP (vendored C sources, third_party/daqp, MIT licence), kept
// alive and warm-started like boomplan.solvers.persistent.DAQPBackend, the cheap
// answer checks of boomplan.step.problem.check_solution (equality residual, bounds,
// stationarity with DAQP's multipliers), then q <- clip(q + dθ) until |e| <= ξ.
//
// It only ever handles the plain case: whenever anything is doubtful (a possibly
// singular Jacobian, DAQP finding nothing, a check failing, a step too large,
// divergence, the iteration cap) it answers DEFER and the Python reference path
// redoes the target from its start, with its full diagnosis. Units: SI, radians.
//
// NewtonKernel.reach_smooth is reach() with awni-smooth's problems (boomplan.methods.smooth):
// the rate box, its quick feasibility test (a box it cannot show feasible defers: Python's
// widening LP decides) and the dense smoothness term H = λM + diag(w), f = −λM c.
//
// The baselines (boomplan.methods.baselines; the block "Baselines" in NewtonKernel): SNS's
// step (kSNS, boomplan.solvers.sns; a target needing a scaled step defers) and MinKE's
// W = M(θ)/max M_ii by CRBA at every iteration (the flag kMass; set_inertias gives the
// model its bodies), with the closed form's dense-W step or the QP's dense H.
//
// NewtonKernel.run plans a run of sub-trajectories with the same loop, doing between
// them what boomplan.methods.paper.WorkingSetPolicy does (eq. (18) weights and boxes in
// begin_target, the test whether end_target would act), until the policy has a decision
// to take or a loop defers: boomplan.planning.kernel_run hands those back to Python.
// run_smooth does the same for awni-smooth (the block "awni-smooth runs"): SmoothPolicy's
// begin_target (the rate box, λM(θ) by CRBA) and its quiet end_target (ramp-down, stalls).
//
// Threads: a KernelModel (a pinocchio::Model) is read only and shared; each
// NewtonKernel owns its pinocchio::Data and DAQP workspace and is used by one plan
// (one thread) at a time. The GIL is released during reach().

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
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
using OutArray = nb::ndarray<nb::numpy, double, nb::ndim<1>>;

// Tolerances of boomplan.tolerances (the Python side checks they match at import).
constexpr double kEqualityTolerance = 1e-6;      // EQUALITY_TOLERANCE, m
constexpr double kBoundTolerance = 1e-8;         // BOUND_TOLERANCE, rad
constexpr double kOptimalityTolerance = 1e-4;    // OPTIMALITY_TOLERANCE
constexpr double kActiveBoundTolerance = 1e-7;   // ACTIVE_BOUND_TOLERANCE, rad
constexpr int kDaqpEquality = 5;                 // DAQP's sense of an equality row
constexpr double kDaqpPrimalTol = 1e-10;         // DAQPBackend.default_settings
constexpr double kClosedFormBoundEdge = 1e-12;   // CLOSED_FORM_BOUND_EDGE, rad

// The step formulation: the daqp-native QP, or the closed form's weighted least-norm step
// (ClosedFormSolver("wln"), with its §4.2 saturation rule for steps that would leave the
// bounds).
enum Step { kQP = 0, kWLN = 1, kSNS = 2 };

// The baselines' additions (boomplan.methods.baselines; see the block "Baselines" below):
// kSNS is SNSStepSolver's step (saturation in the null space, boomplan.solvers.sns); the
// flag kMass, or-ed into the mode, makes W the scaled mass matrix M(θ)/max_i M_ii at every
// Newton iteration (MinKEPolicy, boomplan.weights.mass.scaled_mass_matrix), with the closed
// form (kWLN, dense W) or the QP (kQP, dense H).
constexpr int kMass = 4;
constexpr double kSnsInside = 1e-12;   // SNS_INSIDE, rad
constexpr double kSnsNoTask = 1e-15;   // SNS_NO_TASK, rad

Vector to_vector(const Array1& a, const char* what, long n) {
  if (static_cast<long>(a.shape(0)) != n)
    throw std::invalid_argument(std::string(what) + ": wrong length");
  return Eigen::Map<const Vector>(a.data(), n);
}

OutArray to_numpy(const Vector& v) {
  auto* data = new double[v.size()];
  std::copy(v.data(), v.data() + v.size(), data);
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  size_t shape[1] = {static_cast<size_t>(v.size())};
  return OutArray(data, 1, shape, owner);
}

using BoolArray = nb::ndarray<const bool, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Int8Array = nb::ndarray<const int8_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Int64Array = nb::ndarray<const int64_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using OutRows = nb::ndarray<nb::numpy, double, nb::ndim<2>>;

std::vector<char> to_flags(const BoolArray& a, const char* what, long n) {
  if (static_cast<long>(a.shape(0)) != n)
    throw std::invalid_argument(std::string(what) + ": wrong length");
  return std::vector<char>(a.data(), a.data() + n);
}

// A Pinocchio model of a serial chain of revolute joints, built from its parts.
struct KernelModel {
  pinocchio::Model model;
  pinocchio::FrameIndex tip = 0;
  bool has_inertias = false;  // set_inertias was called: CRBA (kMass) can run
};

// The bodies' inertias and the joints' armature of the boom (boomplan.planning.kernel.
// inertia_parts), for CRBA: per joint its mass, kg, lever (centre of mass in the joint frame),
// m, and rotational inertia about the centre of mass (3 x 3 rows stacked), kg m^2. Called once,
// right after build_model, before the model is shared.
void set_inertias(KernelModel& km, const Array1& masses, const Array2& levers,
                  const Array2& inertias, const Array1& armature) {
  pinocchio::Model& model = km.model;
  const long n = model.nv;
  if (static_cast<long>(masses.shape(0)) != n || static_cast<long>(levers.shape(0)) != n ||
      levers.shape(1) != 3 || static_cast<long>(inertias.shape(0)) != 3 * n ||
      inertias.shape(1) != 3 || static_cast<long>(armature.shape(0)) != n)
    throw std::invalid_argument("set_inertias: inconsistent shapes");
  for (long i = 0; i < n; ++i) {
    const Eigen::Vector3d lever(levers(i, 0), levers(i, 1), levers(i, 2));
    Eigen::Matrix3d I;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) I(r, c) = inertias(3 * i + r, c);
    model.inertias[static_cast<size_t>(i + 1)] =
        pinocchio::Inertia(masses(i), lever, pinocchio::Symmetric3(I));
    model.armature[i] = armature(i);
  }
  km.has_inertias = true;
}

// The boom's chain (chain_model.hpp), with its tip frame.
std::shared_ptr<KernelModel> build_model(const std::vector<int>& parents,
                                         const std::vector<int>& kinds, const Array2& axes,
                                         const Array2& placements, const Array1& lower,
                                         const Array1& upper, int tip_parent,
                                         const Array2& tip_placement) {
  auto out = std::make_shared<KernelModel>();
  out->tip = boomplan_kernel::build_chain(out->model, parents, kinds, axes, placements, lower,
                                          upper, tip_parent, tip_placement, "build_model");
  return out;
}

// The constant parts of the box bounds of one sub-trajectory (WorkingSetPolicy):
//   lb = min(room_lower - q, 0);  ub = max(room_upper - q, 0)            (JointRoomLimit)
//   locked: lb = max(lb, min(q_start - q, 0) + lower_free),
//           ub = min(ub, max(q_start - q, 0) + upper_free)            (DirectionLimit)
//   held:   lb = max(lb, mask_lower);  ub = min(ub, mask_upper)       (WorkingMaskLimit)
struct Box {
  Vector room_lower, room_upper, lower_free, upper_free, mask_lower, mask_upper;
  bool locked = false, held = false;
};

// awni-smooth's additions to one sub-trajectory's step problems (SmoothPolicy.build_problem,
// boomplan.methods.smooth), from its second sub-trajectory on: the rate box
// c ± rate, c = previous − (q − q_start) (RateLimit), intersected with the box above, and
// with the smoothness term H = λM + diag(w), f = −λM c (`dense`; λM row-major, n × n).
struct Smooth {
  Vector previous, rate;
  std::vector<double> inertia;
  bool dense = false;
};

// SmoothPolicy's quick feasibility test (_FIT_SLACK of boomplan.methods.smooth), rad.
constexpr double kFitSlack = 1e-12;
// A fit of that test must reach e within this (INFEASIBLE_FIT_RESIDUAL), m.
constexpr double kFitResidual = 1e-9;

enum Code { kReached = 0, kDefer = 1 };

struct Outcome {
  int code = kDefer;
  std::string reason;
  Vector q, tip;
  int iterations = 0;
  double residual = NAN;
  double solve_time = 0.0;
  std::vector<int> saturated;  // joints the closed form held at a bound (union, ascending)
};

// ---------------------------------------------------------------------------------------
// The policy of WorkingSetPolicy (boomplan.methods.paper) between sub-trajectories, for
// runs of sub-trajectories that need no decision of Python's: begin_target's eq. (18)
// weights and boxes, and the test whether end_target would do anything (lock a free
// direction, a joint at its threshold, a decelerating joint that stopped). The
// arithmetic is that of the Python code, operation by operation, so the weights and
// bounds are bitwise the same (tests/test_kernel.py compares them).

// Tolerances of boomplan.tolerances used by the policy.
constexpr double kOnBoundary = 1e-6;       // ON_BOUNDARY, rad
constexpr double kMaxWeightFactor = 1e6;   // MAX_WEIGHT_FACTOR
constexpr double kLockEpsilon = 1e-9;      // LOCK_EPSILON, rad

// What a run ends on (RUN_* in Python).
enum RunEnd {
  kRunDone = 0,      // every target of the run planned, none needing Python
  kRunDeferred = 1,  // the Newton loop deferred at the next target: Python plans it
  kRunPolicy = 2,    // the last row was reached; its end_target is Python's
};

// The constant part of a WorkingSetPolicy (WorkingSetPolicy.kernel_policy).
struct RunPolicy {
  Vector T, S;                       // T_i and S_i of eq. (18)
  std::vector<char> adaptive, boom;  // eq. (18) applies; a boom joint (not the slew)
  double threshold = 0.0;            // Δθ_threshold, rad
  long ramp_steps = 0;
  bool nearest = false;              // boundary_rule "nearest"
  bool lock_directions = false, switching = false;
  double stop_fraction = 0.0;
};

// The switchable state (WorkingState): constant over a run, since any change ends it.
struct RunState {
  std::vector<char> working;
  std::vector<int> direction;
  std::vector<long> activated_at;
  Vector crossing_motion;
};

// boomplan.weights.adaptive.adaptive_weight: W_i of eq. (18), +inf on the boundary.
double adaptive_weight(double T, double S, double q, double lower, double upper, int direction,
                       double margin) {
  double boundary;
  if (direction > 0)
    boundary = upper;
  else if (direction < 0)
    boundary = lower;
  else
    boundary = upper - q <= q - lower ? upper : lower;
  const double threshold = boundary + (boundary == upper ? -1.0 : 1.0) * margin;
  const double span = std::abs(boundary - threshold);
  const double distance = std::abs(boundary - q);
  if (!(distance > kOnBoundary)) return INFINITY;
  const double factor = span / distance;
  if (!(factor <= kMaxWeightFactor)) return INFINITY;
  return (T + S) * factor;
}

// WorkingSetPolicy.begin_target at sub-trajectory k from q: the weights and the box.
void begin_target(long k, const Vector& q, const RunPolicy& p, const RunState& s,
                  const Vector& q_lower, const Vector& q_upper, Vector& weights, Box& box) {
  const long n = q.size();
  weights = p.T;
  box.room_lower = q_lower;
  box.room_upper = q_upper;
  box.lower_free.resize(n);
  box.upper_free.resize(n);
  box.mask_lower.resize(n);
  box.mask_upper.resize(n);
  box.locked = box.held = false;
  for (long i = 0; i < n; ++i) {
    bool fixed = !s.working[i];
    if (p.adaptive[i] && s.working[i]) {
      // S_i while accelerating (ramp) or decelerating (past the threshold).
      const bool active = k - s.activated_at[i] <= p.ramp_steps || s.crossing_motion[i] > 0.0;
      const double w = adaptive_weight(p.T[i], active ? p.S[i] : 0.0, q[i], q_lower[i],
                                       q_upper[i], p.nearest ? 0 : s.direction[i], p.threshold);
      if (std::isfinite(w))
        weights[i] = w;
      else
        fixed = true;  // on its boundary: cannot move on
    }
    box.lower_free[i] = s.direction[i] > 0 ? 0.0 : -INFINITY;
    box.upper_free[i] = s.direction[i] < 0 ? 0.0 : INFINITY;
    box.mask_lower[i] = fixed ? 0.0 : -INFINITY;
    box.mask_upper[i] = fixed ? 0.0 : INFINITY;
    box.locked = box.locked || s.direction[i] != 0;
    box.held = box.held || fixed;
  }
}

// True when WorkingSetPolicy.end_target after a sub-trajectory from q_before to q_after
// only records the motion (stall_steps unset): no free direction to lock, no working boom
// joint past its threshold, none decelerating that has stopped or stands on its limit.
bool quiet_end(const Vector& q_before, const Vector& q_after, const RunPolicy& p,
               const RunState& s, const Vector& q_lower, const Vector& q_upper) {
  const long n = q_before.size();
  for (long i = 0; i < n; ++i) {
    const double motion = q_after[i] - q_before[i];
    if (p.lock_directions && s.direction[i] == 0 && std::abs(motion) > kLockEpsilon) return false;
  }
  if (!p.switching) return true;
  for (long i = 0; i < n; ++i) {
    if (!(s.working[i] && p.boom[i])) continue;
    const double motion = q_after[i] - q_before[i];
    if (s.crossing_motion[i] > 0.0) {
      const bool stopped = std::abs(motion) <= p.stop_fraction * s.crossing_motion[i];
      // On its limit within ON_BOUNDARY (WorkingSetPolicy.end_target's test).
      const bool on_limit = std::min(q_after[i] - q_lower[i], q_upper[i] - q_after[i]) <= kOnBoundary;
      if (stopped || on_limit) return false;
      continue;
    }
    // Unlocked directions: the threshold the joint is moving towards (_past_threshold).
    const int direction = s.direction[i] != 0 ? s.direction[i] : (motion > 0.0) - (motion < 0.0);
    if (direction == 0) continue;
    const double boundary = direction > 0 ? q_upper[i] : q_lower[i];
    const double threshold = boundary + (boundary == q_upper[i] ? -1.0 : 1.0) * p.threshold;
    if (direction > 0 ? q_after[i] >= threshold : q_after[i] <= threshold) return false;
  }
  return true;
}

// The rows of a run: one per sub-trajectory planned (row-major, as numpy wants them).
struct RunRows {
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  int end = kRunDone;
  long count = 0;
  Rows q, tip, weights;
  std::vector<int> iterations;
  std::vector<double> residual, solve_time;
  std::vector<std::vector<int>> saturated;
};

RunState to_state(const BoolArray& working, const Int8Array& direction,
                  const Int64Array& activated_at, const Array1& crossing_motion, long n) {
  if (static_cast<long>(direction.shape(0)) != n || static_cast<long>(activated_at.shape(0)) != n)
    throw std::invalid_argument("state: wrong length");
  RunState s;
  s.working = to_flags(working, "working", n);
  s.direction.assign(direction.data(), direction.data() + n);
  s.activated_at.assign(activated_at.data(), activated_at.data() + n);
  s.crossing_motion = to_vector(crossing_motion, "crossing_motion", n);
  return s;
}

OutRows to_numpy_rows(const RunRows::Rows& rows) {
  auto* data = new double[rows.size()];
  std::copy(rows.data(), rows.data() + rows.size(), data);
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  size_t shape[2] = {static_cast<size_t>(rows.rows()), static_cast<size_t>(rows.cols())};
  return OutRows(data, 2, shape, owner);
}

// ------------------------------------------------------------------ awni-smooth runs
// SmoothPolicy (boomplan.methods.smooth) between sub-trajectories, for NewtonKernel::
// run_smooth: begin_target is AWNI's (above) plus, from k >= 2, the rate box and λM(θ)
// (CRBA at the sub-trajectory's start); end_target is quiet when AWNI's would be, with
// SmoothPolicy._stopped (|motion| <= rate_i) and the stall rule (_stalled), and then
// carries the motion over: previous = (q_after − q_before)·(Δt_k+1/Δt_k) and
// rate = ā·Δt_k+1² (the ratio and Δt_k+1² computed by Python, per row, as end_target
// computes them). Physical weights, the widening LP and every decision stay Python's.

constexpr double kStalledMotion = 1e-9;  // STALLED_MOTION, rad

// The constant part of a SmoothPolicy (SmoothPolicy.kernel_smooth_run).
struct SmoothRunPolicy {
  RunPolicy base;
  Vector acceleration;   // ā_i, rad/s²
  double scale = 0.0;    // λ of the smoothness term, 1/(kg·m²); 0: off
  long stall_steps = -1; // the stall rule's count (-1: none)
};

// SmoothPolicy.end_target after sub-trajectory k is quiet (only records the motion and
// carries it over): no free direction to lock, no working boom joint past its threshold,
// none decelerating that has ramped down (|motion| <= rate_i) or stands on its limit, none
// stalled. `still_for` is updated as _stalled updates it (the caller keeps it only when
// the end is quiet).
bool smooth_quiet_end(long k, const Vector& q_before, const Vector& q_after,
                      const SmoothRunPolicy& sp, const RunState& s, const Vector& rate,
                      std::vector<long>& still_for, const Vector& q_lower,
                      const Vector& q_upper) {
  const RunPolicy& p = sp.base;
  const long n = q_before.size();
  for (long i = 0; i < n; ++i) {
    const double motion = q_after[i] - q_before[i];
    if (p.lock_directions && s.direction[i] == 0 && std::abs(motion) > kLockEpsilon) return false;
  }
  if (!p.switching) return true;
  for (long i = 0; i < n; ++i) {
    if (!(s.working[i] && p.boom[i])) continue;
    const double motion = q_after[i] - q_before[i];
    if (s.crossing_motion[i] > 0.0) {
      const bool stopped = std::abs(motion) <= rate[i];  // SmoothPolicy._stopped
      const bool on_limit = std::min(q_after[i] - q_lower[i], q_upper[i] - q_after[i]) <= kOnBoundary;
      if (stopped || on_limit) return false;
      continue;
    }
    const int direction = s.direction[i] != 0 ? s.direction[i] : (motion > 0.0) - (motion < 0.0);
    if (direction != 0) {
      const double boundary = direction > 0 ? q_upper[i] : q_lower[i];
      const double threshold = boundary + (boundary == q_upper[i] ? -1.0 : 1.0) * p.threshold;
      if (direction > 0 ? q_after[i] >= threshold : q_after[i] <= threshold) return false;
    }
    if (sp.stall_steps < 0) continue;  // _stalled without the rule: never
    const bool ramping = k - s.activated_at[i] <= p.ramp_steps;
    if (std::abs(motion) > kStalledMotion || ramping) {
      still_for[i] = 0;
      continue;
    }
    still_for[i] += 1;
    if (still_for[i] >= sp.stall_steps) return false;
  }
  return true;
}
// ------------------------------------------------------------ end of awni-smooth runs

class NewtonKernel {
 public:
  explicit NewtonKernel(std::shared_ptr<KernelModel> model)
      : km_(std::move(model)), data_(km_->model), n_(km_->model.nv) {
    J6_.setZero(6, n_);
    H_.assign(static_cast<size_t>(n_ * n_), 0.0);
    f_.assign(static_cast<size_t>(n_), 0.0);
    A_.assign(static_cast<size_t>(3 * n_), 0.0);
    bupper_.assign(static_cast<size_t>(n_ + 3), 0.0);
    blower_.assign(static_cast<size_t>(n_ + 3), 0.0);
    sense_.assign(static_cast<size_t>(n_ + 3), 0);
    x_.assign(static_cast<size_t>(n_), 0.0);
    lam_.assign(static_cast<size_t>(n_ + 3), 0.0);
  }
  ~NewtonKernel() { reset(); }
  NewtonKernel(const NewtonKernel&) = delete;
  NewtonKernel& operator=(const NewtonKernel&) = delete;

  int nq() const { return n_; }

  // Drop the DAQP workspace: the next solve sets DAQP up again, cold.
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

  // FK and the world-aligned tip Jacobian (3 x n), as BoomModel.tip_kinematics.
  void kinematics(const Vector& q, Eigen::Vector3d& tip, Eigen::Ref<Eigen::MatrixXd> J) {
    const pinocchio::Model& model = km_->model;
    pinocchio::computeJointJacobians(model, data_, q);
    tip = pinocchio::updateFramePlacement(model, data_, km_->tip).translation();
    J6_.setZero();
    pinocchio::getFrameJacobian(model, data_, km_->tip, pinocchio::LOCAL_WORLD_ALIGNED, J6_);
    J = J6_.topRows<3>();
  }

  Outcome reach(const Vector& q_start, const Eigen::Vector3d& target, const Vector& weights,
                const Box& box, const Vector& q_lower, const Vector& q_upper, double tolerance,
                int max_iterations, double max_step, double max_condition, int mode,
                const Smooth* smooth = nullptr) {
    const bool mass = (mode & kMass) != 0;  // MinKE: W = M(θ)/max M_ii per iteration
    mode &= ~kMass;
    Outcome out;
    if (mass && (smooth != nullptr || mode == kSNS || !km_->has_inertias)) {
      out.reason = "mass-matrix weights not available here";
      return out;
    }
    Vector q = q_start, lower(n_), upper(n_), step(n_), centre(n_);
    Eigen::Vector3d tip;
    Eigen::MatrixXd J(3, n_);
    double first_residual = -1.0;
    std::vector<char> held(n_, 0);  // saturated in some iteration (reach_target's union)
    std::vector<int> saturated;
    for (int iteration = 0; iteration <= max_iterations; ++iteration) {
      kinematics(q, tip, J);
      const Eigen::Vector3d error = target - tip;
      const double residual = std::sqrt(error.dot(error));
      out.iterations = iteration;
      out.residual = residual;
      if (residual <= tolerance) {
        out.code = kReached;
        out.q = q;
        out.tip = tip;
        for (int i = 0; i < n_; ++i)
          if (held[i]) out.saturated.push_back(i);
        return out;
      }
      if (first_residual < 0.0) {
        first_residual = residual;
      } else if (residual > 10.0 * first_residual) {
        out.reason = "diverging";
        return out;
      }
      if (iteration == max_iterations) {
        out.reason = "iteration cap";
        return out;
      }
      bounds(q, q_start, box, lower, upper);
      if (smooth != nullptr && !rate_box(q, q_start, *smooth, J, error, weights, lower, upper,
                                         centre)) {
        out.reason = "the rate box may need widening";  // Python's LP decides
        return out;
      }
      const auto started = std::chrono::steady_clock::now();
      const char* why =
          mass ? mass_step(q, J, error, lower, upper, max_condition, mode, step, saturated)
          : mode == kSNS ? sns_step(J, error, weights, lower, upper, max_condition, step, saturated)
          : mode == kWLN
              ? wln_step(J, error, weights, lower, upper, max_condition, step, saturated)
              : solve_step(J, error, weights, lower, upper, max_condition, step,
                           smooth != nullptr && smooth->dense ? smooth : nullptr, centre);
      out.solve_time +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      if (why != nullptr) {
        out.reason = why;
        return out;
      }
      if (step.cwiseAbs().maxCoeff() > max_step) {
        out.reason = "step above max_step";
        return out;
      }
      if (mode == kWLN || mode == kSNS)
        for (const int i : saturated) held[i] = 1;
      // The bounds keep q inside the limits; the clip only removes rounding.
      q = (q + step).cwiseMax(q_lower).cwiseMin(q_upper);
    }
    out.reason = "iteration cap";
    return out;
  }

  // A run of sub-trajectories k0, k0 + 1, ... towards the rows of `targets`, each as
  // plan() would plan it with a WorkingSetPolicy (begin_target, the Newton loop of
  // reach(), end_target), for as long as the policy takes no decision: it stops after
  // the first row whose end_target is not quiet (or row `policy_row`, a corner of the
  // path, whose end Python handles), kRunPolicy, with that row's outcome included; or
  // before a row whose Newton loop deferred, kRunDeferred (nothing of that row kept).
  RunRows run(const Vector& q0, const RunRows::Rows& targets, long k0,
              long policy_row, const RunPolicy& policy, const RunState& state,
              const Vector& q_lower, const Vector& q_upper, double tolerance, int max_iterations,
              double max_step, double max_condition, int mode) {
    const long m = targets.rows();
    RunRows rows;
    rows.q.resize(m, n_);
    rows.tip.resize(m, 3);
    rows.weights.resize(m, n_);
    Vector q = q0, weights(n_);
    Box box;
    for (long row = 0; row < m; ++row) {
      begin_target(k0 + row, q, policy, state, q_lower, q_upper, weights, box);
      const Eigen::Vector3d target = targets.row(row).transpose();
      const Outcome out = reach(q, target, weights, box, q_lower, q_upper, tolerance,
                                max_iterations, max_step, max_condition, mode);
      if (out.code != kReached) {
        rows.end = kRunDeferred;
        break;
      }
      rows.q.row(row) = out.q.transpose();
      rows.tip.row(row) = out.tip.transpose();
      rows.weights.row(row) = weights.transpose();
      rows.iterations.push_back(out.iterations);
      rows.residual.push_back(out.residual);
      rows.solve_time.push_back(out.solve_time);
      rows.saturated.push_back(out.saturated);
      rows.count = row + 1;
      if (row == policy_row || !quiet_end(q, out.q, policy, state, q_lower, q_upper)) {
        rows.end = kRunPolicy;
        break;
      }
      q = out.q;
    }
    rows.q.conservativeResize(rows.count, n_);
    rows.tip.conservativeResize(rows.count, 3);
    rows.weights.conservativeResize(rows.count, n_);
    return rows;
  }


  // ---------------------------------------------------------------- awni-smooth runs
  // run() for awni-smooth (SmoothPolicy, the QP step only): per row begin_target's weights
  // and box (AWNI's), from k >= 2 the rate box previous ± rate and, with λ > 0, λM(θ) by
  // CRBA at the row's start (BoomModel.mass_matrix: the upper triangle mirrored, times λ);
  // the Newton loop of reach_smooth (reach() at k = 1); then smooth_quiet_end, and the
  // motion carried over with `ratio[row]` = Δt_k+1/Δt_k and `time2[row]` = Δt_k+1².
  // Ends as run() does; `still_for` holds the stall counts after the last quiet row.
  RunRows run_smooth(const Vector& q0, const RunRows::Rows& targets, long k0, long policy_row,
                     const SmoothRunPolicy& policy, const RunState& state,
                     std::vector<long>& still_for, const Vector& previous0,
                     const Vector& rate0, const Vector& ratio, const Vector& time2,
                     const Vector& q_lower, const Vector& q_upper, double tolerance,
                     int max_iterations, double max_step, double max_condition) {
    const long m = targets.rows();
    RunRows rows;
    rows.q.resize(m, n_);
    rows.tip.resize(m, 3);
    rows.weights.resize(m, n_);
    Vector q = q0, weights(n_);
    Box box;
    Smooth smooth;
    smooth.previous = previous0;
    smooth.rate = rate0;
    smooth.dense = policy.scale > 0.0;
    std::vector<long> trial;
    for (long row = 0; row < m; ++row) {
      const long k = k0 + row;
      begin_target(k, q, policy.base, state, q_lower, q_upper, weights, box);
      if (k >= 2 && smooth.dense) smooth_inertia(q, policy.scale, smooth.inertia);
      const Eigen::Vector3d target = targets.row(row).transpose();
      const Outcome out = reach(q, target, weights, box, q_lower, q_upper, tolerance,
                                max_iterations, max_step, max_condition, kQP,
                                k >= 2 ? &smooth : nullptr);
      if (out.code != kReached) {
        rows.end = kRunDeferred;
        break;
      }
      rows.q.row(row) = out.q.transpose();
      rows.tip.row(row) = out.tip.transpose();
      rows.weights.row(row) = weights.transpose();
      rows.iterations.push_back(out.iterations);
      rows.residual.push_back(out.residual);
      rows.solve_time.push_back(out.solve_time);
      rows.saturated.push_back(out.saturated);
      rows.count = row + 1;
      trial = still_for;
      if (row == policy_row ||
          !smooth_quiet_end(k, q, out.q, policy, state, smooth.rate, trial, q_lower, q_upper)) {
        rows.end = kRunPolicy;
        break;
      }
      still_for.swap(trial);
      // SmoothPolicy.end_target's carry-over (its operations, elementwise).
      for (int i = 0; i < n_; ++i) {
        smooth.previous[i] = (out.q[i] - q[i]) * ratio[row];
        smooth.rate[i] = policy.acceleration[i] * time2[row];
      }
      q = out.q;
    }
    rows.q.conservativeResize(rows.count, n_);
    rows.tip.conservativeResize(rows.count, 3);
    rows.weights.conservativeResize(rows.count, n_);
    return rows;
  }

  // λ M(q) row-major, M by CRBA with its upper triangle mirrored (BoomModel.mass_matrix).
  void smooth_inertia(const Vector& q, double scale, std::vector<double>& out) {
    pinocchio::crba(km_->model, data_, q);
    out.resize(static_cast<size_t>(n_ * n_));
    for (int r = 0; r < n_; ++r)
      for (int c = 0; c < n_; ++c)
        out[static_cast<size_t>(r * n_ + c)] = scale * (r <= c ? data_.M(r, c) : data_.M(c, r));
  }

  // BoomModel.mass_matrix(q) as the kernel computes it (for the tests).
  Eigen::MatrixXd mass_matrix(const Vector& q) {
    std::vector<double> flat;
    smooth_inertia(q, 1.0, flat);
    Eigen::MatrixXd M(n_, n_);
    for (int r = 0; r < n_; ++r)
      for (int c = 0; c < n_; ++c) M(r, c) = flat[static_cast<size_t>(r * n_ + c)];
    return M;
  }
  // ---------------------------------------------------------- end of awni-smooth runs

 private:
  void bounds(const Vector& q, const Vector& q_start, const Box& box, Vector& lower,
              Vector& upper) const {
    for (int i = 0; i < n_; ++i) {
      double lo = std::min(box.room_lower[i] - q[i], 0.0);
      double up = std::max(box.room_upper[i] - q[i], 0.0);
      if (box.locked) {
        const double back = q_start[i] - q[i];
        lo = std::max(lo, std::min(back, 0.0) + box.lower_free[i]);
        up = std::min(up, std::max(back, 0.0) + box.upper_free[i]);
      }
      if (box.held) {
        lo = std::max(lo, box.mask_lower[i]);
        up = std::min(up, box.mask_upper[i]);
      }
      lower[i] = lo;
      upper[i] = up;
    }
  }

  // StepProblem.condition_above's cheap certificate: true when the Jacobian of the free
  // joints (`free`; the unfixed ones, lb < ub, for the QP) is certainly well conditioned
  // (else the Python path decides by SVD).
  bool well_conditioned(const Eigen::MatrixXd& J, const std::vector<char>& free,
                        double limit) const {
    Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
    int count = 0;
    for (int i = 0; i < n_; ++i) {
      if (!free[i]) continue;
      ++count;
      G += J.col(i) * J.col(i).transpose();
    }
    if (count < 3) return false;
    const double trace = G.trace();
    const double det = G.determinant();
    const double bound = limit / 100.0;
    return det > 0.0 && trace * trace * trace < det * bound * bound;
  }

  bool well_conditioned(const Eigen::MatrixXd& J, const Vector& lower, const Vector& upper,
                        double limit) {
    free_.resize(n_);
    for (int i = 0; i < n_; ++i) free_[i] = upper[i] - lower[i] > 0.0;
    return well_conditioned(J, free_, limit);
  }

  // One checked step, or the reason to defer (nullptr: `step` holds the clipped step).
  const char* solve_step(const Eigen::MatrixXd& J, const Eigen::Vector3d& e, const Vector& w,
                         const Vector& lower, const Vector& upper, double max_condition,
                         Vector& step, const Smooth* dense = nullptr,
                         const Vector& centre = Vector()) {
    if (!well_conditioned(J, lower, upper, max_condition)) return "possibly singular";
    // DAQPBackend sets DAQP up afresh when the problem's shape changes (a dense H with a
    // linear term, or not): so does the kernel.
    const bool is_dense = dense != nullptr;
    if (is_dense != dense_) {
      reset();
      std::fill(H_.begin(), H_.end(), 0.0);
      std::fill(f_.begin(), f_.end(), 0.0);
      dense_ = is_dense;
    }
    if (is_dense) {
      // H = λM + diag(w), f = −(λM c) (SmoothPolicy._smoothed).
      std::copy(dense->inertia.begin(), dense->inertia.end(), H_.begin());
      for (int i = 0; i < n_; ++i) {
        H_[static_cast<size_t>(i * (n_ + 1))] += w[i];
        double sum = 0.0;
        for (int j = 0; j < n_; ++j) sum += dense->inertia[static_cast<size_t>(i * n_ + j)] * centre[j];
        f_[static_cast<size_t>(i)] = -sum;
      }
    } else {
      for (int i = 0; i < n_; ++i) H_[static_cast<size_t>(i * (n_ + 1))] = w[i];
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < n_; ++c) A_[static_cast<size_t>(r * n_ + c)] = J(r, c);
    for (int i = 0; i < n_; ++i) {
      bupper_[i] = upper[i];
      blower_[i] = lower[i];
    }
    for (int r = 0; r < 3; ++r) bupper_[n_ + r] = blower_[n_ + r] = e[r];
    int flag = has_model_ ? update() : setup();
    if (flag < 0) {
      reset();
      return "DAQP refused the problem";
    }
    DAQPResult result{};
    result.x = x_.data();
    result.lam = lam_.data();
    daqp_solve(&result, work_);
    has_solved_ = true;
    if (result.exitflag <= 0) {
      reset();  // a failed solve never warm-starts the next one (DAQPBackend)
      return "DAQP found no step";
    }
    const Eigen::Map<const Vector> x(x_.data(), n_);
    const Eigen::Vector3d misfit = J * x - e;
    const double equality = std::sqrt(misfit.dot(misfit));
    double violation = 0.0;
    for (int i = 0; i < n_; ++i)
      violation = std::max({violation, lower[i] - x[i], x[i] - upper[i]});
    if (!(equality <= kEqualityTolerance && violation <= kBoundTolerance) || !x.allFinite()) {
      reset();
      return "step fails the checks";
    }
    step = x.cwiseMax(lower).cwiseMin(upper);
    if (is_dense ? !stationary_dense(J, lower, upper, step) : !stationary(J, w, lower, upper, step)) {
      reset();
      return "stationarity not shown by DAQP's multipliers";
    }
    return nullptr;
  }

  // ClosedFormSolver("wln").solve with its §4.2 saturation rule, pass by pass: held joints
  // (lb = ub) on their bound; per pass, the free joints F take the weighted least-norm
  // step dθ_F = W_F⁻¹J_Fᵀ(J_F W_F⁻¹ J_Fᵀ)⁻¹(e − J_H dθ_H); a free joint below lb − edge is
  // set to lb, above ub + edge to ub, and leaves F (recorded in `saturated`, in the order
  // Python records them); repeat until none is outside. Optimal by construction (the
  // stationarity check is skipped, as in Python). Deferred: a free set the cheap
  // certificate cannot show well conditioned (Python's SVD decides singular vs out of
  // joints), a singular J_F W_F⁻¹ J_Fᵀ, a NaN, a failed check.
  const char* wln_step(const Eigen::MatrixXd& J, const Eigen::Vector3d& e, const Vector& w,
                       const Vector& lower, const Vector& upper, double max_condition,
                       Vector& step, std::vector<int>& saturated) {
    saturated.clear();
    free_.resize(n_);
    for (int i = 0; i < n_; ++i) {
      free_[i] = upper[i] - lower[i] > 0.0;
      step[i] = free_[i] ? 0.0 : lower[i];  // fixed joints sit on their bound
    }
    bool settled = false;
    for (int pass = 0; pass <= n_ && !settled; ++pass) {
      if (!well_conditioned(J, free_, max_condition)) return "possibly singular";
      Eigen::Vector3d remaining = e;
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      for (int i = 0; i < n_; ++i) {
        if (!free_[i]) {
          if (step[i] != 0.0) remaining -= J.col(i) * step[i];
        } else {
          A += J.col(i) * (J.col(i).transpose() / w[i]);
        }
      }
      const Eigen::PartialPivLU<Eigen::Matrix3d> lu(A);
      if (!(std::abs(lu.determinant()) > 0.0)) return "J W⁻¹ Jᵀ singular";
      const Eigen::Vector3d multipliers = lu.solve(remaining);
      for (int i = 0; i < n_; ++i) {
        if (!free_[i]) continue;
        step[i] = J.col(i).dot(multipliers) / w[i];
        if (std::isnan(step[i])) return "a NaN step";
      }
      settled = true;
      for (int i = 0; i < n_; ++i) {
        if (!free_[i]) continue;
        const bool too_low = step[i] < lower[i] - kClosedFormBoundEdge;
        if (!too_low && !(step[i] > upper[i] + kClosedFormBoundEdge)) continue;
        step[i] = too_low ? lower[i] : upper[i];  // §4.2: held at the bound, the rest re-solved
        free_[i] = 0;
        saturated.push_back(i);
        settled = false;
      }
    }
    return checked_step(J, e, lower, upper, step);
  }

  // check_solution's first stationarity test (_stationary_with): DAQP's λ of J dθ = e
  // shows |(W dθ + Jᵀλ)_F| <= tol |W dθ| on the joints F strictly inside their bounds.
  bool stationary(const Eigen::MatrixXd& J, const Vector& w, const Vector& lower,
                  const Vector& upper, const Vector& step) const {
    const Eigen::Map<const Eigen::Vector3d> lam(lam_.data() + n_);
    const Vector gradient = w.cwiseProduct(step);
    const Vector remainder = gradient + J.transpose() * lam;
    double inside = 0.0;
    for (int i = 0; i < n_; ++i) {
      if (step[i] > lower[i] + kActiveBoundTolerance && step[i] < upper[i] - kActiveBoundTolerance)
        inside += remainder[i] * remainder[i];
    }
    const double tol2 = kOptimalityTolerance * kOptimalityTolerance;
    return inside <= tol2 * gradient.dot(gradient);  // NaN: false
  }

  // check_solution's stationarity with a dense H and linear term f (StepProblem.
  // stationarity_residual, which minimises over λ): DAQP's λ of J dθ = e bounds it from
  // above, ‖(H dθ + f + Jᵀλ)_F‖ against ‖H dθ‖ + ‖f‖ (gradient_scale); shown within half
  // the tolerance (a margin for rounding), else not shown (Python decides).
  bool stationary_dense(const Eigen::MatrixXd& J, const Vector& lower, const Vector& upper,
                        const Vector& step) const {
    const Eigen::Map<const Eigen::Vector3d> lam(lam_.data() + n_);
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
        H(H_.data(), n_, n_);
    const Eigen::Map<const Vector> f(f_.data(), n_);
    const Vector quadratic = H * step;
    const double scale = quadratic.norm() + f.norm();
    const Vector remainder = quadratic + f + J.transpose() * lam;
    double inside = 0.0;
    for (int i = 0; i < n_; ++i) {
      if (step[i] > lower[i] + kActiveBoundTolerance && step[i] < upper[i] - kActiveBoundTolerance)
        inside += remainder[i] * remainder[i];
    }
    const double tol = 0.5 * kOptimalityTolerance;
    return std::isfinite(scale) && inside <= tol * tol * scale * scale;  // NaN: false
  }

  // SmoothPolicy.build_problem's rate box from its second sub-trajectory on: `lower` and
  // `upper` (the hard bounds) intersected with c ± rate, `centre` c; false when the quick
  // test (_fits) does not show a step in that box that reaches e (Python's widening decides).
  bool rate_box(const Vector& q, const Vector& q_start, const Smooth& smooth,
                const Eigen::MatrixXd& J, const Eigen::Vector3d& e, const Vector& w,
                Vector& lower, Vector& upper, Vector& centre) {
    for (int i = 0; i < n_; ++i) {
      centre[i] = smooth.previous[i] - (q[i] - q_start[i]);
      lower[i] = std::max(lower[i], centre[i] - smooth.rate[i]);
      upper[i] = std::min(upper[i], centre[i] + smooth.rate[i]);
    }
    return fits(J, e, w, lower, upper);
  }

  // boomplan.methods.smooth._fits, step by step: the box's midpoint on pinned joints and
  // the weighted least-norm step of the rest (slack kFitSlack on the first pass), failing
  // that the least-norm step from the box's midpoint in the box's own scale (weights
  // 1/half-width², exact); each with the saturation passes of saturated_fit().
  bool fits(const Eigen::MatrixXd& J, const Eigen::Vector3d& e, const Vector& w,
            const Vector& lower, const Vector& upper) {
    for (int i = 0; i < n_; ++i)
      if (lower[i] > upper[i]) return false;
    Vector& base = fit_base_;
    Vector& scale = fit_scale_;
    base.resize(n_);
    scale.resize(n_);
    for (int i = 0; i < n_; ++i) {
      const bool free = upper[i] - lower[i] > 0.0;
      base[i] = free ? 0.0 : 0.5 * (lower[i] + upper[i]);
    }
    if (saturated_fit(J, e, w, base, lower, upper, kFitSlack)) return true;
    for (int i = 0; i < n_; ++i) {
      const double half = 0.5 * (upper[i] - lower[i]);
      base[i] = 0.5 * (lower[i] + upper[i]);
      scale[i] = upper[i] - lower[i] > 0.0 ? 1.0 / (half * half) : 1.0;
    }
    return saturated_fit(J, e, scale, base, lower, upper, 0.0);
  }

  // smooth._saturated_fit: base + the w-weighted least-norm correction of the free joints
  // (those whose box is wider than a point; the rest at base), joints that leave the box
  // held at the bound they cross and the rest re-solved, pass by pass (slack on the first
  // pass, 0 after); true when a pass lies inside the box.
  bool saturated_fit(const Eigen::MatrixXd& J, const Eigen::Vector3d& e, const Vector& w,
                     const Vector& base, const Vector& lower, const Vector& upper,
                     double slack) {
    std::vector<char>& free = fit_free_;
    free.assign(static_cast<size_t>(n_), 0);
    Vector& step = fit_step_;
    step = base;
    for (int i = 0; i < n_; ++i) free[i] = upper[i] - lower[i] > 0.0;
    for (int pass = 0; pass < n_; ++pass) {
      int count = 0;
      for (int i = 0; i < n_; ++i) count += free[i] ? 1 : 0;
      if (count < 3) return false;
      Eigen::Vector3d rest = e;
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      for (int i = 0; i < n_; ++i) {
        if (free[i]) {
          A += J.col(i) * (J.col(i).transpose() / w[i]);
          rest -= J.col(i) * base[i];
        } else {
          rest -= J.col(i) * step[i];
        }
      }
      const Eigen::PartialPivLU<Eigen::Matrix3d> lu(A);
      if (!(std::abs(lu.determinant()) > 0.0)) return false;  // singular: not fitting
      const Eigen::Vector3d multipliers = lu.solve(rest);
      if (!multipliers.allFinite()) return false;
      for (int i = 0; i < n_; ++i)
        if (free[i]) step[i] = base[i] + J.col(i).dot(multipliers) / w[i];
      bool outside = false;
      for (int i = 0; i < n_; ++i) {
        const bool too_low = step[i] < lower[i] - slack;
        const bool too_high = step[i] > upper[i] + slack;
        if (!(too_low || too_high)) continue;
        outside = true;
        step[i] = too_low ? lower[i] : upper[i];
        free[i] = 0;
      }
      // A step inside the box must also reach e: a near-singular free set (the pitch
      // joints alone, in one vertical plane) gives one that misses it (NaN: false).
      if (!outside) return (J * step - e).norm() <= kFitResidual;
      slack = 0.0;  // a held joint sits on its bound: the rest must be inside, exactly
    }
    return false;
  }

  // ---------------------------------------------------------------------- Baselines
  // The steps of boomplan.methods.baselines that the paper's methods do not use: MinKE's
  // dense mass-matrix weights (mass_step, wln_dense_step) and SNS (sns_step, sns_critical).

  // W = M(θ)/max_i M_ii (scaled_mass_matrix: CRBA's upper triangle mirrored), then MinKE's
  // step: the closed form with a dense W (kWLN), or the QP with the dense H = W (kQP).
  const char* mass_step(const Vector& q, const Eigen::MatrixXd& J, const Eigen::Vector3d& e,
                        const Vector& lower, const Vector& upper, double max_condition,
                        int mode, Vector& step, std::vector<int>& saturated) {
    pinocchio::crba(km_->model, data_, q);
    Eigen::MatrixXd& W = mass_;
    W = data_.M;
    for (int c = 0; c < n_; ++c)
      for (int r = c + 1; r < n_; ++r) W(r, c) = W(c, r);  // the upper triangle, mirrored
    const double largest = W.diagonal().maxCoeff();
    if (!(largest > 0.0) || !std::isfinite(largest)) return "mass matrix not positive";
    W /= largest;
    if (mode == kWLN) return wln_dense_step(J, e, W, lower, upper, max_condition, step, saturated);
    saturated.clear();
    // DAQPBackend poses H = W with f = 0: reach_smooth's dense problem with λM = W, no
    // diagonal and c = 0.
    Smooth& dense = mass_qp_;
    dense.inertia.assign(W.data(), W.data() + n_ * n_);  // symmetric: row or column major
    dense.dense = true;
    mass_zero_.setZero(n_);
    return solve_step(J, e, mass_zero_, lower, upper, max_condition, step, &dense, mass_zero_);
  }

  // ClosedFormSolver("wln").solve for a dense W, pass by pass: fixed joints (lb = ub) on
  // their bound; the free joints F take the minimiser of ½ΔθᵀWΔθ with the held joints H at
  // their values v_H: with g = W_FH v_H (when some v_H ≠ 0) and r = e − J_H v_H,
  // dθ_F = W_FF⁻¹(J_Fᵀ μ − g), μ = (J_F W_FF⁻¹ J_Fᵀ)⁻¹(r + J_F W_FF⁻¹ g)
  // (weighted_least_norm_step with its linear term); then §4.2's saturation rule as in
  // wln_step. Deferred: what wln_step defers, and a singular W_FF.
  const char* wln_dense_step(const Eigen::MatrixXd& J, const Eigen::Vector3d& e,
                             const Eigen::MatrixXd& W, const Vector& lower, const Vector& upper,
                             double max_condition, Vector& step, std::vector<int>& saturated) {
    saturated.clear();
    free_.resize(n_);
    bool nonzero_held = false;
    for (int i = 0; i < n_; ++i) {
      free_[i] = upper[i] - lower[i] > 0.0;
      step[i] = free_[i] ? 0.0 : lower[i];  // fixed joints sit on their bound
      nonzero_held = nonzero_held || step[i] != 0.0;
    }
    std::vector<int> in, out;
    bool settled = false;
    for (int pass = 0; pass <= n_ && !settled; ++pass) {
      if (!well_conditioned(J, free_, max_condition)) return "possibly singular";
      in.clear();
      out.clear();
      for (int i = 0; i < n_; ++i) (free_[i] ? in : out).push_back(i);
      const long f = static_cast<long>(in.size());
      Eigen::Vector3d remaining = e;
      bool linear = false;
      if (!saturated.empty() || nonzero_held) {
        Eigen::Vector3d held = Eigen::Vector3d::Zero();
        for (const int i : out) held += J.col(i) * step[i];
        remaining -= held;
      }
      for (const int i : out) linear = linear || step[i] != 0.0;
      Eigen::MatrixXd Wf(f, f), Jf(3, f), rhs(f, linear ? 4 : 3);
      for (long a = 0; a < f; ++a) {
        Jf.col(a) = J.col(in[a]);
        rhs.row(a).head<3>() = J.col(in[a]).transpose();
        for (long b = 0; b < f; ++b) Wf(a, b) = W(in[a], in[b]);
        if (linear) {
          double g = 0.0;
          for (const int j : out) g += W(in[a], j) * step[j];
          rhs(a, 3) = g;
        }
      }
      const Eigen::PartialPivLU<Eigen::MatrixXd> wlu(Wf);
      if (!(std::abs(wlu.determinant()) > 0.0)) return "W of the free joints singular";
      const Eigen::MatrixXd solved = wlu.solve(rhs);
      const Eigen::MatrixXd WiJt = solved.leftCols(3);
      Eigen::Vector3d target = remaining;
      if (linear) target += Jf * solved.col(3);
      const Eigen::Matrix3d A = Jf * WiJt;
      const Eigen::PartialPivLU<Eigen::Matrix3d> lu(A);
      if (!(std::abs(lu.determinant()) > 0.0)) return "J W⁻¹ Jᵀ singular";
      const Eigen::Vector3d multipliers = lu.solve(target);
      Vector free_step = WiJt * multipliers;
      if (linear) free_step -= solved.col(3);
      for (long a = 0; a < f; ++a) {
        step[in[a]] = free_step[a];
        if (std::isnan(free_step[a])) return "a NaN step";
      }
      settled = true;
      for (const int i : in) {
        const bool too_low = step[i] < lower[i] - kClosedFormBoundEdge;
        if (!too_low && !(step[i] > upper[i] + kClosedFormBoundEdge)) continue;
        step[i] = too_low ? lower[i] : upper[i];  // §4.2: held at the bound, the rest re-solved
        free_[i] = 0;
        saturated.push_back(i);
        settled = false;
      }
    }
    return checked_step(J, e, lower, upper, step);
  }

  // check_solution without the stationarity test (the closed form's steps are optimal by
  // construction): equality residual, bound violation, finiteness; then the clip.
  const char* checked_step(const Eigen::MatrixXd& J, const Eigen::Vector3d& e,
                           const Vector& lower, const Vector& upper, Vector& step) const {
    const Eigen::Vector3d misfit = J * step - e;
    double violation = 0.0;
    for (int i = 0; i < n_; ++i)
      violation = std::max({violation, lower[i] - step[i], step[i] - upper[i]});
    if (!(misfit.norm() <= kEqualityTolerance && violation <= kBoundTolerance) || !step.allFinite())
      return "step fails the checks";
    step = step.cwiseMax(lower).cwiseMin(upper);
    return nullptr;
  }

  // SNSStepSolver.solve (boomplan.solvers.sns), pass by pass: pinned joints at their bound
  // (Δθ_N); the free joints F take a = W_F⁻¹J_Fᵀ(J_F W_F⁻¹ J_Fᵀ)⁻¹ e and
  // b = Δθ_N + W_F⁻¹J_Fᵀ(J_F W_F⁻¹ J_Fᵀ)⁻¹(−J Δθ_N); a step a + b inside the bounds (within
  // SNS_INSIDE) is the answer, checked as check_solution does (stationarity shown with the
  // multipliers of the solve, else deferred); otherwise the most critical joint
  // (sns_critical) is saturated at the bound it exceeds. Deferred: a free set the cheap
  // certificate cannot show well conditioned (Python's SVD decides: singular, or out of
  // joints with a scaled step, task scale s < 1, whose events stay Python's), a singular
  // J_F W_F⁻¹ J_Fᵀ, a NaN, a failed check.
  const char* sns_step(const Eigen::MatrixXd& J, const Eigen::Vector3d& e, const Vector& w,
                       const Vector& lower, const Vector& upper, double max_condition,
                       Vector& step, std::vector<int>& saturated) {
    saturated.clear();
    free_.resize(n_);
    Vector& null_step = sns_null_;
    Vector& a = sns_a_;
    Vector& b = sns_b_;
    null_step.resize(n_);
    a.resize(n_);
    b.resize(n_);
    for (int i = 0; i < n_; ++i) {
      free_[i] = upper[i] - lower[i] > 0.0;
      null_step[i] = free_[i] ? 0.0 : lower[i];
    }
    for (int pass = 0; pass <= n_; ++pass) {
      if (!well_conditioned(J, free_, max_condition)) return "possibly singular or out of joints";
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      for (int i = 0; i < n_; ++i)
        if (free_[i]) A += J.col(i) * (J.col(i).transpose() / w[i]);
      const Eigen::PartialPivLU<Eigen::Matrix3d> lu(A);
      if (!(std::abs(lu.determinant()) > 0.0)) return "J W⁻¹ Jᵀ singular";
      const Eigen::Vector3d rest = -(J * null_step);
      const Eigen::Vector3d ma = lu.solve(e), mb = lu.solve(rest);
      for (int i = 0; i < n_; ++i) {
        a[i] = free_[i] ? J.col(i).dot(ma) / w[i] : 0.0;
        b[i] = free_[i] ? null_step[i] + J.col(i).dot(mb) / w[i] : null_step[i];
        step[i] = a[i] + b[i];
        if (std::isnan(step[i])) return "a NaN step";
      }
      bool inside = true;
      for (int i = 0; i < n_; ++i)
        inside = inside && step[i] >= lower[i] - kSnsInside && step[i] <= upper[i] + kSnsInside;
      if (inside) {
        const char* why = checked_step(J, e, lower, upper, step);
        if (why != nullptr) return why;
        return sns_stationary(J, w, lower, upper, step, ma + mb)
                   ? nullptr
                   : "stationarity not shown by the solve's multipliers";
      }
      const int critical = sns_critical(a, b, lower, upper);
      if (critical < 0) return "no critical joint";
      null_step[critical] = step[critical] > upper[critical] ? upper[critical] : lower[critical];
      free_[critical] = 0;
      saturated.push_back(critical);
    }
    return "SNS passes exhausted";
  }

  // task_scaling_factor's critical joint (boomplan.solvers.sns): per free joint the interval
  // [s_low, s_high] of task scales s with lower <= b + s a <= upper; the joint of the
  // smallest s_high if that is below 1, else the one of the largest s_low (first of equals,
  // as numpy's argmin/argmax); -1 on a NaN.
  int sns_critical(const Vector& a, const Vector& b, const Vector& lower,
                   const Vector& upper) const {
    int high_at = -1, low_at = -1;
    double highest_low = 0.0, lowest_high = 0.0;
    for (int i = 0; i < n_; ++i) {
      if (!free_[i]) continue;
      double s_low = -INFINITY, s_high = INFINITY;
      if (std::abs(a[i]) > kSnsNoTask) {
        const double ends_lo = (lower[i] - b[i]) / a[i], ends_hi = (upper[i] - b[i]) / a[i];
        if (std::isnan(ends_lo) || std::isnan(ends_hi)) return -1;
        s_low = std::min(ends_lo, ends_hi);
        s_high = std::max(ends_lo, ends_hi);
      } else if (b[i] < lower[i] - kSnsInside || b[i] > upper[i] + kSnsInside) {
        s_low = INFINITY;  // the task does not move it, and it is outside: feasible for none
        s_high = -INFINITY;
      }
      if (high_at < 0 || s_high < lowest_high) {
        lowest_high = s_high;
        high_at = i;
      }
      if (low_at < 0 || s_low > highest_low) {
        highest_low = s_low;
        low_at = i;
      }
    }
    return lowest_high < 1.0 ? high_at : low_at;
  }

  // check_solution's first stationarity test with the solve's multipliers λ = −μ, μ of
  // J_F W_F⁻¹ J_Fᵀ μ = e − J Δθ_N: |(W dθ − Jᵀμ)_F| <= tol |W dθ| on the joints F strictly
  // inside their bounds (an upper bound of Python's least-squares residual).
  bool sns_stationary(const Eigen::MatrixXd& J, const Vector& w, const Vector& lower,
                      const Vector& upper, const Vector& step, const Eigen::Vector3d& mu) const {
    const Vector gradient = w.cwiseProduct(step);
    const Vector remainder = gradient - J.transpose() * mu;
    double inside = 0.0;
    for (int i = 0; i < n_; ++i) {
      if (step[i] > lower[i] + kActiveBoundTolerance && step[i] < upper[i] - kActiveBoundTolerance)
        inside += remainder[i] * remainder[i];
    }
    const double tol2 = kOptimalityTolerance * kOptimalityTolerance;
    return inside <= tol2 * gradient.dot(gradient);  // NaN: false
  }

  Eigen::MatrixXd mass_;  // mass_step's W
  Smooth mass_qp_;        // mass_step's dense QP data
  Vector mass_zero_, sns_null_, sns_a_, sns_b_;
  // ------------------------------------------------------------------ end of Baselines

  void fill_problem() {
    qp_.n = n_;
    qp_.m = n_ + 3;
    qp_.ms = n_;
    qp_.H = H_.data();
    qp_.f = f_.data();
    qp_.A = A_.data();
    qp_.bupper = bupper_.data();
    qp_.blower = blower_.data();
    qp_.break_points = nullptr;
    qp_.nh = 0;
    qp_.problem_type = 0;
  }

  // daqp.Model.setup on a fresh model, then DAQPBackend's settings (primal_tol).
  int setup() {
    reset();
    work_ = static_cast<DAQPWorkspace*>(calloc(1, sizeof(DAQPWorkspace)));
    allocate_daqp_settings(work_);
    std::fill(sense_.begin(), sense_.end(), 0);
    for (int r = 0; r < 3; ++r) sense_[n_ + r] = kDaqpEquality;
    fill_problem();
    qp_.sense = sense_.data();
    c_float setup_time = 0.0;
    const int flag = setup_daqp_main(&qp_, work_, &setup_time, 0);
    if (flag < 0) {
      // setup_daqp freed the settings on failure
      free(work_);
      work_ = nullptr;
      return flag;
    }
    has_model_ = true;
    has_solved_ = false;
    work_->settings->primal_tol = kDaqpPrimalTol;
    return flag;
  }

  // daqp.Model.update(H, A, bupper, blower) without sense: the working set of the
  // previous solve is the warm start.
  int update() {
    fill_problem();
    qp_.sense = has_solved_ ? work_->sense : sense_.data();
    int mask = DAQP_UPDATE_Rinv | DAQP_UPDATE_M | DAQP_UPDATE_d | DAQP_UPDATE_sense;
    if (dense_) mask |= DAQP_UPDATE_v;  // DAQPBackend passes its linear term f
    return daqp_update_ldp(mask, work_, &qp_);
  }

  std::shared_ptr<KernelModel> km_;
  pinocchio::Data data_;
  int n_;
  pinocchio::Data::Matrix6x J6_;
  std::vector<double> H_, f_, A_, bupper_, blower_, x_, lam_;
  std::vector<int> sense_;
  std::vector<char> free_;  // the closed form's free joints (a workspace, no allocation)
  std::vector<char> fit_free_;  // fits()'s workspace
  Vector fit_step_, fit_base_, fit_scale_;  // fits()'s workspace
  bool dense_ = false;  // the DAQP workspace holds a dense H with a linear term
  DAQPWorkspace* work_ = nullptr;
  DAQPProblem qp_{};
  bool has_model_ = false, has_solved_ = false;
};

}  // namespace

// The per-target box of reach() and reach_smooth() from their arguments (lengths checked).
Box to_box(const Array1& room_lower, const Array1& room_upper, const Array1& lower_free,
           const Array1& upper_free, const Array1& mask_lower, const Array1& mask_upper,
           bool locked, bool held, long n) {
  Box box;
  box.room_lower = to_vector(room_lower, "room_lower", n);
  box.room_upper = to_vector(room_upper, "room_upper", n);
  box.lower_free = to_vector(lower_free, "lower_free", n);
  box.upper_free = to_vector(upper_free, "upper_free", n);
  box.mask_lower = to_vector(mask_lower, "mask_lower", n);
  box.mask_upper = to_vector(mask_upper, "mask_upper", n);
  box.locked = locked;
  box.held = held;
  return box;
}

// What reach() and reach_smooth() return to Python: (reached, q or None, iterations,
// residual, tip or None, solve time, reason, saturated joints).
nb::tuple reach_answer(const Outcome& out) {
  nb::object q = nb::none(), tip = nb::none();
  if (out.code == kReached) {
    q = nb::cast(to_numpy(out.q));
    tip = nb::cast(to_numpy(out.tip));
  }
  return nb::make_tuple(out.code == kReached, q, out.iterations, out.residual, tip,
                        out.solve_time, out.reason, out.saturated);
}

NB_MODULE(_newton_kernel, m) {
  m.doc() = "boomplan's compiled Newton kernel (Pinocchio C++ kinematics + vendored DAQP).";
  m.attr("PINOCCHIO_VERSION") = PINOCCHIO_VERSION;

  nb::class_<KernelModel>(m, "KernelModel")
      .def_prop_ro("nq", [](const KernelModel& k) { return k.model.nq; });
  m.def("set_inertias", &set_inertias, nb::arg("model"), nb::arg("masses"), nb::arg("levers"),
        nb::arg("inertias"), nb::arg("armature"));
  m.def("build_model", &build_model, nb::arg("parents"), nb::arg("kinds"), nb::arg("axes"),
        nb::arg("placements"), nb::arg("lower"), nb::arg("upper"), nb::arg("tip_parent"),
        nb::arg("tip_placement"));

  nb::class_<RunPolicy>(m, "RunPolicy")
      .def(
          "__init__",
          [](RunPolicy* p, const Array1& T, const Array1& S, const BoolArray& adaptive,
             const BoolArray& boom, double threshold, long ramp_steps, bool nearest,
             bool lock_directions, bool switching, double stop_fraction) {
            const long n = static_cast<long>(T.shape(0));
            new (p) RunPolicy();
            p->T = to_vector(T, "T", n);
            p->S = to_vector(S, "S", n);
            p->adaptive = to_flags(adaptive, "adaptive", n);
            p->boom = to_flags(boom, "boom", n);
            p->threshold = threshold;
            p->ramp_steps = ramp_steps;
            p->nearest = nearest;
            p->lock_directions = lock_directions;
            p->switching = switching;
            p->stop_fraction = stop_fraction;
          },
          nb::arg("T"), nb::arg("S"), nb::arg("adaptive"), nb::arg("boom"), nb::arg("threshold"),
          nb::arg("ramp_steps"), nb::arg("nearest"), nb::arg("lock_directions"),
          nb::arg("switching"), nb::arg("stop_fraction"))
      .def("begin_target",
           [](const RunPolicy& p, long k, const Array1& q, const BoolArray& working,
              const Int8Array& direction, const Int64Array& activated_at,
              const Array1& crossing_motion, const Array1& q_lower, const Array1& q_upper) {
             const long n = static_cast<long>(p.T.size());
             const RunState s = to_state(working, direction, activated_at, crossing_motion, n);
             Vector weights(n);
             Box box;
             begin_target(k, to_vector(q, "q", n), p, s, to_vector(q_lower, "q_lower", n),
                          to_vector(q_upper, "q_upper", n), weights, box);
             return nb::make_tuple(to_numpy(weights), to_numpy(box.lower_free),
                                   to_numpy(box.upper_free), to_numpy(box.mask_lower),
                                   to_numpy(box.mask_upper), box.locked, box.held);
           })
      .def("quiet_end",
           [](const RunPolicy& p, const Array1& q_before, const Array1& q_after,
              const BoolArray& working, const Int8Array& direction,
              const Int64Array& activated_at, const Array1& crossing_motion,
              const Array1& q_lower, const Array1& q_upper) {
             const long n = static_cast<long>(p.T.size());
             const RunState s = to_state(working, direction, activated_at, crossing_motion, n);
             return quiet_end(to_vector(q_before, "q_before", n), to_vector(q_after, "q_after", n),
                              p, s, to_vector(q_lower, "q_lower", n),
                              to_vector(q_upper, "q_upper", n));
           });

  nb::class_<NewtonKernel>(m, "NewtonKernel")
      .def(nb::init<std::shared_ptr<KernelModel>>(), nb::arg("model"))
      .def_prop_ro("nq", &NewtonKernel::nq)
      .def("reset", &NewtonKernel::reset)
      .def("tip_kinematics",
           [](NewtonKernel& k, const Array1& q) {
             const Vector qv = to_vector(q, "q", k.nq());
             Eigen::Vector3d tip;
             Eigen::MatrixXd J(3, k.nq());
             k.kinematics(qv, tip, J);
             Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Jr = J;
             auto* data = new double[Jr.size()];
             std::copy(Jr.data(), Jr.data() + Jr.size(), data);
             nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<double*>(p); });
             size_t shape[2] = {3, static_cast<size_t>(k.nq())};
             nb::ndarray<nb::numpy, double, nb::ndim<2>> Jout(data, 2, shape, owner);
             return nb::make_tuple(to_numpy(tip), Jout);
           })
      .def(
          "reach",
          [](NewtonKernel& k, const Array1& q_start, const Array1& target, const Array1& weights,
             const Array1& room_lower, const Array1& room_upper, const Array1& lower_free,
             const Array1& upper_free, const Array1& mask_lower, const Array1& mask_upper,
             bool locked, bool held, const Array1& q_lower, const Array1& q_upper,
             double tolerance, int max_iterations, double max_step, double max_condition,
             int mode) {
            const long n = k.nq();
            const Vector qs = to_vector(q_start, "q_start", n);
            const Eigen::Vector3d goal = to_vector(target, "target", 3);
            const Vector w = to_vector(weights, "weights", n);
            const Box box = to_box(room_lower, room_upper, lower_free, upper_free, mask_lower,
                                   mask_upper, locked, held, n);
            const Vector lo = to_vector(q_lower, "q_lower", n);
            const Vector up = to_vector(q_upper, "q_upper", n);
            Outcome out;
            {
              // Inputs are copied above: nothing below touches a Python object.
              nb::gil_scoped_release release;
              out = k.reach(qs, goal, w, box, lo, up, tolerance, max_iterations, max_step,
                            max_condition, mode);
            }
            return reach_answer(out);
          },
          nb::arg("q_start"), nb::arg("target"), nb::arg("weights"), nb::arg("room_lower"),
          nb::arg("room_upper"), nb::arg("lower_free"), nb::arg("upper_free"),
          nb::arg("mask_lower"), nb::arg("mask_upper"), nb::arg("locked"), nb::arg("held"),
          nb::arg("q_lower"), nb::arg("q_upper"), nb::arg("tolerance"),
          nb::arg("max_iterations"), nb::arg("max_step"), nb::arg("max_condition"),
          nb::arg("mode"))
      .def(
          "reach_smooth",
          [](NewtonKernel& k, const Array1& q_start, const Array1& target, const Array1& weights,
             const Array1& room_lower, const Array1& room_upper, const Array1& lower_free,
             const Array1& upper_free, const Array1& mask_lower, const Array1& mask_upper,
             bool locked, bool held, const Array1& previous, const Array1& rate,
             const Array2& inertia, const Array1& q_lower, const Array1& q_upper,
             double tolerance, int max_iterations, double max_step, double max_condition) {
            // reach() with awni-smooth's rate box and smoothness term (struct Smooth);
            // `inertia` λM (n × n), or 0 × 0 without the smoothness term.
            const long n = k.nq();
            const Vector qs = to_vector(q_start, "q_start", n);
            const Eigen::Vector3d goal = to_vector(target, "target", 3);
            const Vector w = to_vector(weights, "weights", n);
            const Box box = to_box(room_lower, room_upper, lower_free, upper_free, mask_lower,
                                   mask_upper, locked, held, n);
            Smooth smooth;
            smooth.previous = to_vector(previous, "previous", n);
            smooth.rate = to_vector(rate, "rate", n);
            const size_t rows = inertia.shape(0), cols = inertia.shape(1);
            if (rows != 0 || cols != 0) {
              if (static_cast<long>(rows) != n || static_cast<long>(cols) != n)
                throw std::invalid_argument("inertia: wrong shape");
              smooth.inertia.assign(inertia.data(), inertia.data() + n * n);
              smooth.dense = true;
            }
            const Vector lo = to_vector(q_lower, "q_lower", n);
            const Vector up = to_vector(q_upper, "q_upper", n);
            Outcome out;
            {
              nb::gil_scoped_release release;  // inputs copied: no Python object below
              out = k.reach(qs, goal, w, box, lo, up, tolerance, max_iterations, max_step,
                            max_condition, kQP, &smooth);
            }
            return reach_answer(out);
          },
          nb::arg("q_start"), nb::arg("target"), nb::arg("weights"), nb::arg("room_lower"),
          nb::arg("room_upper"), nb::arg("lower_free"), nb::arg("upper_free"),
          nb::arg("mask_lower"), nb::arg("mask_upper"), nb::arg("locked"), nb::arg("held"),
          nb::arg("previous"), nb::arg("rate"), nb::arg("inertia"), nb::arg("q_lower"),
          nb::arg("q_upper"), nb::arg("tolerance"), nb::arg("max_iterations"),
          nb::arg("max_step"), nb::arg("max_condition"))
      .def(
          "run",
          [](NewtonKernel& k, const RunPolicy& policy, const Array1& q0, const Array2& targets,
             long k0, long policy_row, const BoolArray& working, const Int8Array& direction,
             const Int64Array& activated_at, const Array1& crossing_motion,
             const Array1& q_lower, const Array1& q_upper, double tolerance, int max_iterations,
             double max_step, double max_condition, int mode) {
            const long n = k.nq();
            if (policy.T.size() != n) throw std::invalid_argument("policy: wrong length");
            if (targets.shape(1) != 3) throw std::invalid_argument("targets: 3 columns");
            const Vector q = to_vector(q0, "q0", n);
            const RunRows::Rows goals = Eigen::Map<const RunRows::Rows>(
                targets.data(), static_cast<long>(targets.shape(0)), 3);
            const RunState state = to_state(working, direction, activated_at, crossing_motion, n);
            const Vector lo = to_vector(q_lower, "q_lower", n);
            const Vector up = to_vector(q_upper, "q_upper", n);
            RunRows rows;
            {
              nb::gil_scoped_release release;  // inputs copied: no Python object below
              rows = k.run(q, goals, k0, policy_row, policy, state, lo, up, tolerance,
                           max_iterations, max_step, max_condition, mode);
            }
            return nb::make_tuple(rows.end, to_numpy_rows(rows.q), to_numpy_rows(rows.tip),
                                  to_numpy_rows(rows.weights), rows.iterations, rows.residual,
                                  rows.solve_time, rows.saturated);
          },
          nb::arg("policy"), nb::arg("q0"), nb::arg("targets"), nb::arg("k0"),
          nb::arg("policy_row"), nb::arg("working"), nb::arg("direction"),
          nb::arg("activated_at"), nb::arg("crossing_motion"), nb::arg("q_lower"),
          nb::arg("q_upper"), nb::arg("tolerance"), nb::arg("max_iterations"),
          nb::arg("max_step"), nb::arg("max_condition"), nb::arg("mode"));
  // awni-smooth runs (see the block of that name above).
  nb::class_<SmoothRunPolicy>(m, "SmoothRunPolicy")
      .def(
          "__init__",
          [](SmoothRunPolicy* p, const RunPolicy& base, const Array1& acceleration,
             double scale, long stall_steps) {
            new (p) SmoothRunPolicy();
            p->base = base;
            p->acceleration = to_vector(acceleration, "acceleration", base.T.size());
            p->scale = scale;
            p->stall_steps = stall_steps;
          },
          nb::arg("base"), nb::arg("acceleration"), nb::arg("scale"), nb::arg("stall_steps"));
  m.def(
      "run_smooth",
      [](NewtonKernel& k, const SmoothRunPolicy& policy, const Array1& q0, const Array2& targets,
         long k0, long policy_row, const BoolArray& working, const Int8Array& direction,
         const Int64Array& activated_at, const Array1& crossing_motion,
         const Int64Array& still_for, const Array1& previous, const Array1& rate,
         const Array1& ratio, const Array1& time2, const Array1& q_lower, const Array1& q_upper,
         double tolerance, int max_iterations, double max_step, double max_condition) {
        const long n = k.nq();
        if (policy.base.T.size() != n) throw std::invalid_argument("policy: wrong length");
        if (targets.shape(1) != 3) throw std::invalid_argument("targets: 3 columns");
        const long m = static_cast<long>(targets.shape(0));
        const Vector q = to_vector(q0, "q0", n);
        const RunRows::Rows goals = Eigen::Map<const RunRows::Rows>(targets.data(), m, 3);
        const RunState state = to_state(working, direction, activated_at, crossing_motion, n);
        if (static_cast<long>(still_for.shape(0)) != n)
          throw std::invalid_argument("still_for: wrong length");
        std::vector<long> stills(still_for.data(), still_for.data() + n);
        const Vector prev = to_vector(previous, "previous", n);
        const Vector r0 = to_vector(rate, "rate", n);
        const Vector ratios = to_vector(ratio, "ratio", m);
        const Vector times = to_vector(time2, "time2", m);
        const Vector lo = to_vector(q_lower, "q_lower", n);
        const Vector up = to_vector(q_upper, "q_upper", n);
        RunRows rows;
        {
          nb::gil_scoped_release release;  // inputs copied: no Python object below
          rows = k.run_smooth(q, goals, k0, policy_row, policy, state, stills, prev, r0, ratios,
                              times, lo, up, tolerance, max_iterations, max_step, max_condition);
        }
        return nb::make_tuple(rows.end, to_numpy_rows(rows.q), to_numpy_rows(rows.tip),
                              to_numpy_rows(rows.weights), rows.iterations, rows.residual,
                              rows.solve_time, rows.saturated, stills);
      },
      nb::arg("kernel"), nb::arg("policy"), nb::arg("q0"), nb::arg("targets"), nb::arg("k0"),
      nb::arg("policy_row"), nb::arg("working"), nb::arg("direction"), nb::arg("activated_at"),
      nb::arg("crossing_motion"), nb::arg("still_for"), nb::arg("previous"), nb::arg("rate"),
      nb::arg("ratio"), nb::arg("time2"), nb::arg("q_lower"), nb::arg("q_upper"),
      nb::arg("tolerance"), nb::arg("max_iterations"), nb::arg("max_step"),
      nb::arg("max_condition"));
  m.def(
      "smooth_mass_matrix",
      [](NewtonKernel& k, const Array1& q) {
        const Eigen::MatrixXd M = k.mass_matrix(to_vector(q, "q", k.nq()));
        RunRows::Rows rows = M;
        return to_numpy_rows(rows);
      },
      nb::arg("kernel"), nb::arg("q"));
  // boomplan.metrics.evaluate's dynamics at K states in one call: the diagonal of M(q) by
  // CRBA (BoomModel.mass_matrix_diagonals) and tau = M(q)a + C(q, v)v + g(q) by RNEA
  // (BoomModel.joint_torques_many), row by row in C++ instead of two Python calls per row.
  // Needs the bodies' inertias (set_inertias); Pinocchio's default gravity, -9.81 m/s^2 on z.
  m.def(
      "dynamics_rows",
      [](const KernelModel& km, const Array2& q, const Array2& v, const Array2& a) {
        if (!km.has_inertias)
          throw std::invalid_argument("dynamics_rows: the model has no inertias (set_inertias)");
        const long n = km.model.nq;
        const long rows = static_cast<long>(q.shape(0));
        for (const Array2* x : {&q, &v, &a})
          if (static_cast<long>(x->shape(0)) != rows || static_cast<long>(x->shape(1)) != n)
            throw std::invalid_argument("dynamics_rows: q, v and a must all be (K, nq)");
        const RunRows::Rows Q = Eigen::Map<const RunRows::Rows>(q.data(), rows, n);
        const RunRows::Rows V = Eigen::Map<const RunRows::Rows>(v.data(), rows, n);
        const RunRows::Rows A = Eigen::Map<const RunRows::Rows>(a.data(), rows, n);
        RunRows::Rows diagonal(rows, n), torque(rows, n);
        {
          nb::gil_scoped_release release;  // inputs copied: no Python object below
          pinocchio::Data data(km.model);  // per call: the model is shared between threads
          for (long k = 0; k < rows; ++k) {
            const Vector qk = Q.row(k).transpose();
            pinocchio::crba(km.model, data, qk);
            diagonal.row(k) = data.M.diagonal().transpose();
            torque.row(k) =
                pinocchio::rnea(km.model, data, qk, V.row(k).transpose(), A.row(k).transpose())
                    .transpose();
          }
        }
        return nb::make_tuple(to_numpy_rows(diagonal), to_numpy_rows(torque));
      },
      nb::arg("model"), nb::arg("q"), nb::arg("v"), nb::arg("a"));
  m.attr("RUN_DONE") = static_cast<int>(kRunDone);
  m.attr("RUN_DEFERRED") = static_cast<int>(kRunDeferred);
  m.attr("RUN_POLICY") = static_cast<int>(kRunPolicy);
  m.attr("STEP_QP") = static_cast<int>(kQP);
  m.attr("STEP_WLN") = static_cast<int>(kWLN);
  m.attr("STEP_SNS") = static_cast<int>(kSNS);
  m.attr("WEIGHTS_MASS") = kMass;
}
