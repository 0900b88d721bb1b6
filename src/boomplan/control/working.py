"""AWNI's rules in velocity form: working sections, locked directions, eq. (18) weights, switching.

Liu et al. (2023), §4 and Algorithm 2, carried from sub-trajectories to control
cycles:

* **A move** lasts while the command keeps its direction (within the
  controller's angle tolerance). It starts from rest; a stop or a new direction
  brakes the boom to rest first and then starts a new move.
* **Working set.** At most ``max_working`` boom joints work (the slew always
  may, as in the planner); at the start of a move the most distal ones with
  room in the direction of their weighted least-norm velocity W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹v
  towards the command (T_i weights; the pseudo-inverse when the columns are
  too few), or, with no share in it, room both ways.
* **Directions.** A joint never reverses within a move. The shares' signs are
  provisional, since they ignore the obstacle rows, the bounds and the
  curvature of a straight line: a working joint is *pending* until it first
  moves (faster than :data:`~boomplan.tolerances.LOCK_SPEED`: a rounding-level
  q̇ is no move) and is then locked to that sign. A joint whose share of the tip
  velocity is below :data:`DORMANT_SHARE` of the largest (or none at all) serves
  only the command's noise: it is *dormant* (held) until the move's line needs it (the
  controller wakes it when the others cannot reach the target's full scale)
  and is then locked to the sign it moves with. The move's line is the
  direction the other joints' shares give (within half the angle tolerance of
  the command, else the command's own).
* **Weights**: eq. (18), W_i = (T_i + S_i)(θ_boundary − θ_threshold)/(θ_boundary − θ)
  (:func:`boomplan.weights.adaptive_weights`), every cycle, towards the limit
  in the joint's direction; S_i = T_i for ``ramp_time`` after switch-on and
  while decelerating, else 0.
* **Switching.** A working joint past its threshold (Δθ_threshold before its
  limit) decelerates (S_i > 0 and its eq. (18) weight climbing); once it is
  slow enough to stop within one cycle (|q̇_i| ≤ a_i dt) it is switched off for
  the rest of the move and the most distal idle joint that has room in its own
  direction takes over. A joint already past its threshold is never switched on.
"""

from __future__ import annotations

import contextlib

import numpy as np

from boomplan.model.boom import BoomModel
from boomplan.tolerances import LOCK_SPEED, ON_BOUNDARY
from boomplan.weights import (
    PAPER_CONSTANT_WEIGHTS,
    boundary_towards,
    threshold_towards,
)

__all__ = ["MoveRules", "constant_weights"]

#: A joint whose share of the least-norm velocity is below this fraction of the
#: largest share gets no direction: it is held still for the move.
SHARE_EPSILON = 1e-9

#: A working joint whose share of the tip velocity at a move's start is below this
#: fraction of the largest joint's is dormant (held until the move's line needs it).
DORMANT_SHARE = 0.1

#: Singular values of the weighted Jacobian below this fraction of the largest count as
#: zero when the shares are computed (a rank-deficient set of working columns).
RANK_TOLERANCE = 1e-9

#: Largest weight given to the QP (a joint this close to its limit is held by its
#: viable speed bound anyway); keeps the QP's Hessian well conditioned.
MAX_WEIGHT = 1e4


def constant_weights(boom: BoomModel) -> np.ndarray:
    """T_i per joint: the paper's [6, 5, 4, 3, 2, 1] (n…1 for n sections); the slew: boom1's."""
    n_boom = len(boom.boom_indices)
    if n_boom == len(PAPER_CONSTANT_WEIGHTS):
        boom_weights = np.array(PAPER_CONSTANT_WEIGHTS)
    else:
        boom_weights = np.arange(n_boom, 0, -1, dtype=float)
    T = np.empty(boom.nq)
    T[list(boom.boom_indices)] = boom_weights
    if boom.slew_index is not None:
        T[boom.slew_index] = boom_weights[0]
    return T


class MoveRules:
    """The working set, directions and weights of the current move (see the module doc).

    Args:
        boom: The boom.
        adaptive: eq. (18) weights (AWNI) or constant T_i (WNI).
        max_working: Most boom joints working at once (None: all).
        threshold: Δθ_threshold, rad.
        ramp_time: How long S_i applies after a joint is switched on, s.
        unit_weights: NI: every T_i = 1.
    """

    def __init__(
        self,
        boom: BoomModel,
        adaptive: bool,
        max_working: int | None,
        threshold: float,
        ramp_time: float,
        unit_weights: bool = False,
    ) -> None:
        self.boom = boom
        nq = boom.nq
        self.T = np.ones(nq) if unit_weights else constant_weights(boom)
        self.adaptive = adaptive
        self.max_working = max_working
        self.threshold = threshold
        self.ramp_time = ramp_time
        self.is_boom = np.zeros(nq, dtype=bool)
        self.is_boom[list(boom.boom_indices)] = True
        self.working = np.zeros(nq, dtype=bool)
        self.direction = np.zeros(nq)
        #: Working joints whose direction is not yet locked: free to move either way
        #: until they first move, then locked to that sign for the rest of the move.
        self.pending = np.zeros(nq, dtype=bool)
        #: Working joints held at rest until the move's line needs them (see start_move).
        self.dormant = np.zeros(nq, dtype=bool)
        #: Unit direction of the move's line, world frame.
        self.line = np.zeros(3)
        #: cos of the largest angle between the line and the command at a move's start.
        self.line_cos = float(np.cos(np.radians(2.5)))
        self.retired = np.zeros(nq, dtype=bool)
        self.decelerating = np.zeros(nq, dtype=bool)
        self.switched_on = np.zeros(nq)
        self.weights = self.T.copy()
        self._q_ref = 0.5 * (boom.lower + boom.upper)
        self._S = np.zeros(nq)
        self._ramping = np.zeros(nq, dtype=bool)
        self._span = np.zeros(nq)
        self._ramp_end = np.inf
        self._margin = np.zeros(nq)
        self._watch_at = np.full(nq, np.inf)
        self._watch_sign = np.ones(nq)
        self._names: tuple[str, ...] = ()
        self.boundary = np.array(boom.upper)
        self.threshold_at = np.array(boom.upper)
        #: Counts changes of the working set or directions (for caches built on them).
        self.version = 0

    # ------------------------------------------------------------------ queries
    @property
    def working_names(self) -> tuple[str, ...]:
        """Joints free to move this move (working with a direction), in ``q`` order."""
        return self._names

    def _refresh_names(self) -> None:
        # Directions are fixed within a move: eq. (18)'s boundary and threshold too.
        sign = self.direction.astype(np.int8)
        boom = self.boom
        self.boundary = boundary_towards(self._q_ref, boom.lower, boom.upper, sign)
        self.threshold_at = threshold_towards(
            self._q_ref, boom.lower, boom.upper, sign, self.threshold
        )
        self._span = np.abs(self.boundary - self.threshold_at)
        # After this, no joint is within ramp_time of its switch-on (eq. (18)'s S_i).
        self._ramp_end = float(self.switched_on.max()) + self.ramp_time
        # Switching watches the active boom joints: (q − θ_threshold)·d ≥ 0 is past it.
        active = self.working & self.is_boom & (self.direction != 0)
        self._watch_at = np.where(active, self.threshold_at, np.inf)
        self._watch_sign = np.where(active, self.direction, 1.0)
        self.version += 1
        free = self.working & (self.direction != 0)
        self._names = tuple(n for n, f in zip(self.boom.joint_names, free, strict=True) if f)

    def past_threshold(self, q: np.ndarray, i: int, direction: float) -> bool:
        """Whether joint i is within Δθ_threshold of the limit in ``direction``."""
        if direction == 0:
            return False
        lo, hi = self.boom.lower[i], self.boom.upper[i]
        th = threshold_towards(q[i], lo, hi, 1 if direction > 0 else -1, self.threshold)  # type: ignore[arg-type]
        return bool(q[i] >= th) if direction > 0 else bool(q[i] <= th)

    def _shares(self, J: np.ndarray, v: np.ndarray, working: np.ndarray) -> np.ndarray:
        """The T-weighted least-norm least-squares velocity of the ``working`` joints for ``v``.

        W^-1/2 (J W^-1/2)⁺ v (rad/s per m/s of command), 0 for the other joints; with
        full row rank this is W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹v. Fewer than three working columns
        (the slew and one section at the start of a move) make JW⁻¹Jᵀ singular:
        solving it would return rounding noise of arbitrary sign (or raise,
        depending on the last bits of q), so the pseudo-inverse drops singular
        values below :data:`RANK_TOLERANCE` of the largest instead.
        """
        shares = np.zeros(self.boom.nq)
        cols = np.flatnonzero(working)
        if cols.size == 0:
            return shares
        scale = 1.0 / np.sqrt(self.T[cols])
        with contextlib.suppress(np.linalg.LinAlgError):  # SVD did not converge: no direction
            shares[cols] = scale * (np.linalg.pinv(J[:, cols] * scale, rcond=RANK_TOLERANCE) @ v)
        return shares if np.all(np.isfinite(shares)) else np.zeros(self.boom.nq)

    # ------------------------------------------------------------------ moves
    def start_move(self, t: float, q: np.ndarray, J: np.ndarray, v: np.ndarray) -> list[str]:
        """New move towards command ``v``: initial working set and directions. Returns events."""
        self._q_ref = q
        self.working[:] = ~self.is_boom
        self.retired[:] = False
        self.decelerating[:] = False
        self.direction[:] = 0.0
        candidates = [int(i) for i in np.flatnonzero(self.is_boom)[::-1]]  # most distal first
        limit = len(candidates) if self.max_working is None else self.max_working
        chosen: list[int] = []
        for i in candidates:
            if len(chosen) == limit:
                break
            trial = self.working.copy()
            trial[[*chosen, i]] = True
            share = self._shares(J, v, trial)[i]
            # No share: the joint may still serve the line's curvature later (dormant),
            # if it has room both ways.
            ways = (share,) if share != 0.0 else (1.0, -1.0)
            if not any(self.past_threshold(q, i, way) for way in ways):
                chosen.append(i)
        self.working[chosen] = True
        self.switched_on[self.working] = t
        shares = self._shares(J, v, self.working)
        self._lock(shares, self.working)
        self._split(J, v, shares)
        self._refresh_names()
        return [f"move starts: {', '.join(self._names) or 'no joint can move'}"]

    def _split(self, J: np.ndarray, v: np.ndarray, shares: np.ndarray) -> None:
        """The move's line, and which working joints are pending and which dormant.

        The shares ignore the obstacle rows, the bounds and the curvature of a straight
        line, so their signs are provisional (eq. (18)'s boundary): a joint is locked to
        the sign it first moves with (pending until then). A joint whose share of the tip
        velocity is below :data:`DORMANT_SHARE` of the largest serves only the command's
        noise (a hand's tremor across the move): it is dormant, and the move's line is
        the direction the other joints' shares give, so long as that is within
        ``line_cos`` of the command; the controller wakes a dormant joint when the line
        needs it, and the joint is then locked to the sign it moves with.
        """
        free = self.working & (self.direction != 0)
        contribution = np.abs(shares) * np.sqrt((J * J).sum(axis=0))
        small = contribution < DORMANT_SHARE * contribution.max(initial=0.0)
        # A working joint without a direction (no share at all) is dormant too.
        dormant = self.working & (small | (self.direction == 0))
        line = J @ np.where(dormant, 0.0, shares)
        norm, speed = float(np.sqrt(line @ line)), float(np.sqrt(v @ v))
        if not dormant.any() or norm == 0.0 or line @ v < self.line_cos * norm * speed:
            dormant[:] = False
            line, norm = v, speed
        self.dormant[:] = dormant
        self.pending[:] = free & ~dormant
        self.line = line / norm if norm > 0.0 else np.zeros(3)

    def _lock(self, shares: np.ndarray, which: np.ndarray) -> None:
        largest = float(np.abs(shares).max(initial=0.0))
        for i in np.flatnonzero(which):
            if abs(shares[i]) > SHARE_EPSILON * largest and largest > 0.0:
                self.direction[i] = 1.0 if shares[i] > 0 else -1.0
            else:
                self.direction[i] = 0.0

    def lock_moved(self, qd: np.ndarray) -> None:
        """Lock each pending joint that moved this cycle (|q̇| above
        :data:`~boomplan.tolerances.LOCK_SPEED`, rad/s) to the sign it moved with; a
        rounding-level q̇ leaves it pending."""
        moved = (self.pending | self.dormant) & (np.abs(qd) > LOCK_SPEED)
        if not moved.any():
            return
        self.direction[moved] = np.sign(qd[moved])
        self.pending[moved] = False
        self.dormant[moved] = False
        self._refresh_names()

    def end_move(self) -> None:
        """The boom is at rest: no joint works until the next move."""
        self.working[:] = False
        self.pending[:] = False
        self.dormant[:] = False
        self.direction[:] = 0.0
        self.decelerating[:] = False
        self._refresh_names()

    # ---------------------------------------------------------------- weights
    def update_weights(self, t: float, q: np.ndarray) -> np.ndarray:
        """This cycle's W_i (eq. (18) for AWNI, T_i for WNI/NI), clipped to MAX_WEIGHT.

        Eq. (18) as in :func:`boomplan.weights.adaptive_weights`, in place:
        W_i = (T_i + S_i) |θ_boundary − θ_threshold| / |θ_boundary − θ|. A joint that
        function holds (+inf: on its boundary, or a factor above 1e6) gets MAX_WEIGHT
        here as well, since every such weight exceeds it.
        """
        if not self.adaptive:
            return self.weights
        w, S = self.weights, self._S
        if t < self._ramp_end or self.decelerating.any():
            np.subtract(t, self.switched_on, out=S)
            np.less(S, self.ramp_time, out=self._ramping)
            np.logical_or(self._ramping, self.decelerating, out=self._ramping)
            np.multiply(self._ramping, self.T, out=S)
            S += self.T  # T_i + S_i, with S_i = T_i while ramping or decelerating
        else:
            S = self.T  # no joint ramping or decelerating: S_i = 0
        np.subtract(self.boundary, q, out=w)
        np.abs(w, out=w)
        np.maximum(w, ON_BOUNDARY, out=w)
        np.divide(self._span, w, out=w)
        w *= S
        np.minimum(w, MAX_WEIGHT, out=w)
        return w

    # -------------------------------------------------------------- switching
    def switch(
        self,
        t: float,
        q: np.ndarray,
        qd: np.ndarray,
        a_dt: np.ndarray,
        J: np.ndarray,
        v: np.ndarray,
    ) -> list[str]:
        """Algorithm 2 after a cycle: deceleration past the threshold, switch-off, take-over."""
        # Fast path: no active joint past its threshold and none decelerating.
        np.subtract(q, self._watch_at, out=self._margin)
        self._margin *= self._watch_sign
        if self._margin.max() < 0.0 and not self.decelerating.any():
            return []
        active = self.working & self.is_boom & (self.direction != 0)
        past = np.where(self.direction > 0, q >= self.threshold_at, q <= self.threshold_at)
        crossing = active & ~self.decelerating & past
        stopping = active & self.decelerating & (np.abs(qd) <= a_dt)
        if not (crossing.any() or stopping.any()):
            return []
        events: list[str] = []
        names = self.boom.joint_names
        for i in np.flatnonzero(crossing):
            self.decelerating[i] = True
            events.append(f"{names[i]} past its threshold: decelerating")
        for i in np.flatnonzero(stopping):
            self.working[i] = False
            self.retired[i] = True
            self.decelerating[i] = False
            events.append(f"{names[i]} stopped near its limit: switched off")
            events.extend(self._take_over(t, q, J, v, names[i]))
        self._q_ref = q
        self._refresh_names()
        return events

    def _take_over(
        self, t: float, q: np.ndarray, J: np.ndarray, v: np.ndarray, off: str
    ) -> list[str]:
        for j in np.flatnonzero(self.is_boom & ~self.working & ~self.retired)[::-1]:
            trial = self.working.copy()
            trial[j] = True
            share = self._shares(J, v, trial)[j]
            if share == 0.0 or self.past_threshold(q, int(j), share):
                self.retired[j] = True  # no room its way for this move
                continue
            self.working[j] = True
            self.direction[j] = 1.0 if share > 0 else -1.0
            self.pending[j] = True
            self.switched_on[j] = t
            return [f"{self.boom.joint_names[j]} switched on, replaces {off}"]
        return []
