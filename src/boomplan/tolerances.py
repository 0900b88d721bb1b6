"""Every numerical tolerance of the planning core, once, with the reason for its value.

Units: rad for joint angles and steps, m for tip positions; the others are
dimensionless. Modules import them from here (some re-export them under their
old names for their users); a value changed here changes behaviour, and
``tests/test_reproduce_unchanged.py`` shows where.
"""

from __future__ import annotations

__all__ = [
    "ACTIVE_BOUND_TOLERANCE",
    "ACTIVE_ROW_TOLERANCE",
    "BOUNDED_FIT_SOLVER_TOLERANCE",
    "BOUND_TOLERANCE",
    "CLOSED_FORM_BOUND_EDGE",
    "DIRECTION_EPSILON",
    "EQUALITY_TOLERANCE",
    "INEQUALITY_TOLERANCE",
    "INFEASIBLE_FIT_RESIDUAL",
    "LIMIT_TOLERANCE",
    "LOCK_EPSILON",
    "LOCK_SPEED",
    "MAX_CONDITION",
    "MAX_WEIGHT_FACTOR",
    "MIN_AXIS_NORM",
    "MIN_SEGMENT",
    "MIN_TASK_SCALE",
    "MOTION_EPSILON",
    "NEAR_AXIS_RADIUS",
    "NEAR_SINGULAR_CONDITION",
    "NORMAL_EQUATIONS_STATIONARITY",
    "ON_BOUNDARY",
    "ON_LIMIT",
    "OPTIMALITY_TOLERANCE",
    "PATH_CUT_ROUNDING",
    "PATH_REMAINDER",
    "PRINCIPAL_MOMENT_ROUNDING",
    "PROXQP_MULTIPLIER_SCALE",
    "SLEW_VERTICAL_TOLERANCE",
    "SNS_INSIDE",
    "SNS_NO_TASK",
    "STALLED_MOTION",
    "START_TOLERANCE",
    "UNIT_AXIS_TOLERANCE",
]

# ----------------------------------------------------------------- configurations
#: A configuration counts as inside its joint limits within this, rad: rounding
#: of a degree conversion (1e-16 rad) passes, a real violation does not.
LIMIT_TOLERANCE = 1e-9

#: Largest gap between the path's start and the tip at q0, m: a path started
#: from a rounded tip position passes, a path from the wrong pose does not.
START_TOLERANCE = 1e-3

# ----------------------------------------------------------------- step checks
#: Largest accepted ‖JΔθ − e‖ of a step, m. Well below the Newton tolerance
#: (0.1 mm), so an inexact solver costs an iteration, never accuracy.
EQUALITY_TOLERANCE = 1e-6

#: Largest accepted bound violation of a step, rad (the step is then clipped):
#: far below a joint's travel per sub-trajectory, above DAQP's 1e-10 primal tolerance.
BOUND_TOLERANCE = 1e-8

#: Largest accepted distance from stationarity of a step, relative to ‖WΔθ‖.
#: Exact solvers reach 1e-14, ProxQP at its default accuracy 1e-5; a step with
#: a null-space component added, i.e. not the minimiser, is at order 1.
OPTIMALITY_TOLERANCE = 1e-4

#: A joint within this (rad) of a bound counts as held there by the optimality check.
ACTIVE_BOUND_TOLERANCE = 1e-7

#: Largest accepted violation of an inequality row G Δθ ≤ h (obstacle rows), in the
#: rows' unit (m): the same scale as BOUND_TOLERANCE, far below any clearance.
INEQUALITY_TOLERANCE = 1e-8

#: A row within this (m) of its bound counts as active in the optimality check.
ACTIVE_ROW_TOLERANCE = 1e-7

#: A stationarity residual the 3 × 3 normal equations show below this is trusted;
#: above it, lstsq judges again (the normal equations lose accuracy near rank deficiency).
NORMAL_EQUATIONS_STATIONARITY = 1e-8

#: Condition number of the working joints' Jacobian beyond which the step is
#: refused as singular (a fully stretched boom, or too few working joints).
MAX_CONDITION = 1e8

#: A step problem is infeasible when even the bound-respecting least-squares fit
#: of JΔθ = e misses e by more than this, m (far below ξ, far above rounding).
INFEASIBLE_FIT_RESIDUAL = 1e-9

#: Tolerance of scipy's bounded least squares (BVLS) in that infeasibility test: near
#: machine precision, so that the fit residual is exact to far below INFEASIBLE_FIT_RESIDUAL.
BOUNDED_FIT_SOLVER_TOLERANCE = 1e-14

#: ProxQP's box multipliers count as active above this fraction of the largest one
#: (a multiplier of the wrong sign at that size is a wrong answer, not rounding).
PROXQP_MULTIPLIER_SCALE = 1e-6

# ----------------------------------------------------------------- step algorithms
#: The closed form's saturation rule treats a step within this of a bound as
#: inside it, rad (rounding of the least-norm solve; check_solution clips later).
CLOSED_FORM_BOUND_EDGE = 1e-12

#: SNS: tolerance of the bound test inside the saturation loop, rad.
SNS_INSIDE = 1e-12

#: SNS: |a_i| below this (rad) means joint i does not take part in the task.
SNS_NO_TASK = 1e-15

#: SNS: a task scale below this is no progress: the step is infeasible.
MIN_TASK_SCALE = 1e-6

# ----------------------------------------------------------------- weights and holds
#: Distance from its boundary (rad) within which a joint counts as standing on it
#: (and is held still). Closer, its eq. (18) weight would pass ~1e5 × T_i for a
#: motion of at most a micro-radian: no use to the step, and a weight spread of
#: 1e12 that made DAQP report a feasible step problem infeasible (found by the
#: property tests, boom4 4e-12 rad from its limit).
ON_BOUNDARY = 1e-6

#: Largest boundary weight factor (the weight over the joint's constant weight) a
#: joint moving towards its boundary is given; beyond it the joint is held instead
#: (:func:`boomplan.weights.hold.held_near_boundary`). Eq. (18)'s factor at
#: ON_BOUNDARY is Δθ_threshold / 1e-6 ≤ 1.6e5 for thresholds up to 9°, so AWNI
#: is held by ON_BOUNDARY first; WLN's 1 + |∂H/∂θ| grows as 1/d² and passes this
#: about 1e-3 rad from a limit, where a spread of 1e12 made DAQP fail (issue 13).
MAX_WEIGHT_FACTOR = 1e6

# ----------------------------------------------------------------- motion
#: A joint step below this (rad) gives no direction: the joint is left free.
DIRECTION_EPSILON = 1e-9

#: Motion (rad) of a free joint over a sub-trajectory that locks its direction.
LOCK_EPSILON = 1e-9

#: Speed (rad/s) a pending or dormant joint of the TipController must exceed in a
#: cycle to be locked to the sign it moved with. A joint the QP leaves at rest comes
#: out at rounding level (3.3e-24 rad/s seen, review 3's F4), whose sign the last bits
#: of q decide: two controllers 1e-12 rad apart locked boom4 opposite ways. Ten times
#: the agreement of the Python and compiled control paths (1e-10,
#: tests/test_control_kernel.py) and DAQP's primal tolerance (1e-10), far below any real
#: start of motion (a_max·dt ≈ 1e-3 rad/s per cycle).
LOCK_SPEED = 1e-9

#: A working joint that moved less than this (rad) in the last sub-trajectory
#: counts as stalled when the planner picks a joint to swap out.
STALLED_MOTION = 1e-9

#: A joint "moves" in a sub-trajectory when |Δθ| exceeds this, rad (metrics).
MOTION_EPSILON = 1e-9

# ----------------------------------------------------------------- diagnostics
#: Distance (rad) from a limit within which the diagnostics call a joint on it.
ON_LIMIT = 1e-6

#: Horizontal distance from the slew axis (m) within which slewing hardly moves the tip.
NEAR_AXIS_RADIUS = 1.0

#: Condition number of the tip Jacobian beyond which a pose is called near-singular
#: (a hundredth of MAX_CONDITION, where the step is refused: the hint comes first).
NEAR_SINGULAR_CONDITION = 1e6

# ----------------------------------------------------------------- paths
#: Shortest polyline segment accepted, m. Below it a segment cannot be cut into a
#: target (the end-on-vertex rule merges pieces shorter than PATH_REMAINDER), and a
#: nanometre is far below any boom's precision: such a segment is refused.
MIN_SEGMENT = 1e-9

#: Cutting a segment into steps: length / step within this (dimensionless, a count
#: of steps) below a whole number counts as that number, so that 0.3 m / 0.1 m,
#: which rounds to 2.9999999999999996, gives 3 pieces and not 2 and a sliver.
PATH_CUT_ROUNDING = 1e-9

#: A segment's remainder after its whole steps becomes a target of its own only
#: when longer than this times max(1 m, segment length), m: a shorter one is
#: rounding, and the last whole step is moved onto the vertex instead.
PATH_REMAINDER = 1e-9

# ----------------------------------------------------------------- boom models
#: Shortest joint axis accepted in a URDF (urdfdom normalises it, but not a
#: vanishing one), in the file's unit (a direction: dimensionless).
MIN_AXIS_NORM = 1e-6

#: A joint axis counts as a unit vector after Pinocchio parses it within this
#: (dimensionless): float rounding of a normalised axis is ~1e-16.
UNIT_AXIS_TOLERANCE = 1e-6

#: The triangle inequality of principal moments, I1 + I2 ≥ I3 (kg·m²), is
#: checked relative to I3 within this (dimensionless): a flat plate, which meets
#: it with equality, passes through the rounding of the eigenvalue solve.
PRINCIPAL_MOMENT_ROUNDING = 1e-9

#: The slew joint counts as vertical when |axis_z| ≥ 1 − this (dimensionless;
#: about 4.5e-5 rad, 0.0026°, of tilt): exact axes from a URDF pass, a tilted one not.
SLEW_VERTICAL_TOLERANCE = 1e-9
