"""A boom as a Pinocchio model: kinematics and dynamics behind a small interface.

Any serial boom described by a URDF can be planned: revolute joints with
finite limits, a tip frame, and optionally a slewing joint about the vertical.
Pinocchio provides forward kinematics, the world-aligned position Jacobian, the
joint-space mass matrix (CRBA) and inverse dynamics (RNEA).

Units: metres, kilograms, seconds and radians. Degrees appear only in the
``*_degrees`` helpers, for the edges of the program (command line, reports).
"""

from __future__ import annotations

import functools
import os
import threading
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import pinocchio as pin

from boomplan.errors import InvalidInputError, UnknownJointError
from boomplan.model.locking import LockedJoints, check_locked_joints, lock_joints
from boomplan.model.sections import (
    SectionFrames,
    section_radii_from_text,
    section_radii_from_urdf,
)
from boomplan.model.urdf_check import (
    build_pinocchio_model_from_text,
    check_model,
    read_urdf_file,
)
from boomplan.tolerances import LIMIT_TOLERANCE
from boomplan.validation import finite_array

__all__ = [
    "BoomModel",
    "bundled_urdf",
    "load_boom",
    "load_boom_xml",
    "paper_boom",
    "second_boom",
]


@functools.cache
def _mirror_indices(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Flat indices of the strictly lower triangle of an n × n matrix and of the upper
    entries they mirror ((i, j) ← (j, i)), once per size (np.tril_indices takes ~0.1 ms)."""
    rows, cols = np.tril_indices(n, -1)
    below, above = rows * n + cols, cols * n + rows
    below.flags.writeable = above.flags.writeable = False
    return below, above


class BoomModel:
    """A serial boom loaded from URDF, with its tip frame and slew joint.

    The configuration vector ``q`` has one angle (rad) per actuated joint, in
    the URDF's chain order (for the bundled booms: ``slew, boom1 … boomN``).

    Attributes:
        name: The robot name from the URDF.
        source: The file the boom was loaded from (None if built from text).
        joint_names: Actuated joints, in configuration order.
        lower: Lower joint limits, rad, shape (nq,).
        upper: Upper joint limits, rad, shape (nq,).
        slew_index: Index of the slewing joint in ``q``, or None.
        boom_indices: Indices of the boom (luffing) joints, base to tip. These
            are the paper's "links" #1…#n; the slew is not one of them.
        tip_frame: Name of the frame whose origin is planned.
        locked_joints: Joints fixed at a value (rad or m) before planning, by
            name (read-only; empty if none).
        urdf_text: The URDF the boom was built from (None for a ``pin.Model``);
            the Meshcat view reads its ``<visual>`` elements.

    ``BoomModel(model, ...)`` keeps a copy of ``model``: editing the
    ``pin.Model`` afterwards changes nothing here.
    """

    def __init__(
        self,
        model: pin.Model,
        tip: str = "tip",
        slew: str | None = "slew",
        source: Path | None = None,
    ) -> None:
        if not isinstance(model, pin.Model):
            raise InvalidInputError(
                f"model must be a pinocchio.Model, got {type(model).__name__} (for a URDF file "
                "use boomplan.load_boom, for URDF text boomplan.load_boom_xml)"
            )
        if not isinstance(tip, str) or not (slew is None or isinstance(slew, str)):
            raise InvalidInputError(f"tip and slew must be names (strings), got {tip!r}, {slew!r}")
        # A copy: the limits below and the kinematics must describe the same model.
        model = pin.Model(model)
        check_model(model, tip=tip, slew=slew, source=source)
        self._model = model
        self.locked_joints: Mapping[str, float] = MappingProxyType({})
        self.urdf_text: str | None = None
        self._workspaces = threading.local()
        self.name: str = model.name
        self.source = source
        self.tip_frame = tip
        self._tip_id = model.getFrameId(tip)
        self.joint_names: tuple[str, ...] = tuple(model.names[i] for i in range(1, model.njoints))
        self.lower = np.array(model.lowerPositionLimit, dtype=float)
        self.upper = np.array(model.upperPositionLimit, dtype=float)
        self.lower.flags.writeable = False
        self.upper.flags.writeable = False
        self.slew_index: int | None = None if slew is None else self.joint_names.index(slew)
        self.boom_indices: tuple[int, ...] = tuple(
            i for i in range(len(self.joint_names)) if i != self.slew_index
        )
        self._axis_inertia = _inertia_about_own_axes(model)
        self._sections = SectionFrames(model, self.boom_indices, tip)
        self._set_section_radii(section_radii_from_urdf(source, self.boom_joint_names))

    def _set_section_radii(self, radii: np.ndarray) -> None:
        """The sections' radii, m, one per boom joint (read only once set)."""
        radii = np.array(radii, dtype=float)
        if radii.shape != (len(self.boom_indices),):
            raise InvalidInputError(
                f"section radii: one per boom joint ({len(self.boom_indices)}), "
                f"got shape {radii.shape}"
            )
        radii.flags.writeable = False
        self._section_radii = radii

    @classmethod
    def from_pinocchio(
        cls,
        model: pin.Model,
        tip: str = "tip",
        slew: str | None = "slew",
        locked_joints: LockedJoints | None = None,
    ) -> BoomModel:
        """A boom from a Pinocchio model, copied and checked like a loaded URDF.

        Args:
            model: A ``pinocchio.Model`` (e.g. ``pin.buildModelFromUrdf(...)``, or
                ``robot.model`` of example-robot-data). It is copied: later edits
                to it change nothing here.
            tip: Name of the frame whose origin is planned.
            slew: Name of the slewing joint, or None.
            locked_joints: Joints to fix at a value before planning, rad (revolute)
                or m (prismatic), e.g. ``{"panda_finger_joint1": 0.0}``.

        Raises:
            BoomModelError: the model cannot be planned with (joint types,
                limits, masses, chain, tip, slew).
            UnknownJointError: a locked joint is not in the model.
        """
        if not isinstance(model, pin.Model):
            raise InvalidInputError(
                f"from_pinocchio takes a pinocchio.Model, got {type(model).__name__}"
            )
        return cls._locked(model, tip, slew, None, None, locked_joints)

    @classmethod
    def _locked(
        cls,
        model: pin.Model,
        tip: str,
        slew: str | None,
        source: Path | None,
        text: str | None,
        locked_joints: LockedJoints | None,
    ) -> BoomModel:
        locked = check_locked_joints(locked_joints)
        where = f"{source}: " if source else ""
        boom = cls(lock_joints(model, locked, where), tip=tip, slew=slew, source=source)
        boom.locked_joints = MappingProxyType(locked)
        boom.urdf_text = text
        if text is not None:  # the text the model was built from (no file for load_boom_xml)
            boom._set_section_radii(section_radii_from_text(text, boom.boom_joint_names, source))
        return boom

    # ------------------------------------------------------- thread workspaces
    @property
    def _data(self) -> pin.Data:
        """This thread's Pinocchio ``Data``: the workspace of FK, Jacobians, CRBA, RNEA.

        A BoomModel is shared by many threads at once (one boom, many plans);
        a ``Data`` written by two threads between ``forwardKinematics`` and
        ``updateFramePlacement`` gives one thread the other's tip. So each
        thread gets its own, made on first use; the model itself is read only.
        """
        data = getattr(self._workspaces, "data", None)
        if data is None:
            data = self._model.createData()
            self._workspaces.data = data
        return data

    def __getstate__(self) -> dict[str, Any]:
        # Workspaces are per thread and per object: never copied or pickled.
        state = self.__dict__.copy()
        del state["_workspaces"]
        state["locked_joints"] = dict(self.locked_joints)  # a mappingproxy does not pickle
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        # Used by copy.copy, copy.deepcopy and pickle: a fresh set of workspaces, and
        # limits and section radii as read-only as the original's (pickle and deepcopy
        # restore arrays writable; plan_many keeps a boom's spec, radii included).
        self.__dict__.update(state)
        self.locked_joints = MappingProxyType(dict(state.get("locked_joints", {})))
        self._workspaces = threading.local()
        for name in ("lower", "upper", "_section_radii"):
            limits = getattr(self, name)
            if limits.flags.writeable:
                limits = limits.copy()
                limits.flags.writeable = False
                setattr(self, name, limits)

    # ------------------------------------------------------------------ basics
    @property
    def nq(self) -> int:
        """Number of actuated joints (the length of ``q``)."""
        return len(self.joint_names)

    @property
    def pinocchio_model(self) -> pin.Model:
        """The underlying Pinocchio model (read it, do not modify it)."""
        return self._model

    @property
    def boom_joint_names(self) -> tuple[str, ...]:
        """Names of the boom joints (all actuated joints but the slew), base to tip."""
        return tuple(self.joint_names[i] for i in self.boom_indices)

    @property
    def axis_inertias(self) -> np.ndarray:
        """Moment of inertia of each joint's own body about that joint's axis, kg·m².

        For joint i this is the inertia of the body it carries (its link plus any
        link fixed to it), about joint i's axis, by the parallel-axis theorem:
        aᵀ(I_c + m(‖c‖²·1 − c cᵀ))a. It is the J_i of the paper's eq. (16).
        """
        return self._axis_inertia.copy()

    @property
    def velocity_limits(self) -> np.ndarray:
        """Speed limit of each joint, rad/s: the URDF's ``velocity=`` (model.velocityLimit)."""
        return np.array(self._model.velocityLimit, dtype=float)

    @property
    def effort_limits(self) -> np.ndarray:
        """Effort limit of each joint, N·m: the URDF's ``effort=`` (Pinocchio's effortLimit)."""
        return np.array(self._model.effortLimit, dtype=float)

    @property
    def acceleration_limits(self) -> np.ndarray:
        """Default acceleration limit of each joint, rad/s² (not in URDF; see boomplan.timing)."""
        from boomplan.timing.limits import default_acceleration_limits

        return default_acceleration_limits(self.velocity_limits)

    @property
    def jerk_limits(self) -> np.ndarray:
        """Default jerk limit of each joint, rad/s³ (not in URDF; see boomplan.timing)."""
        from boomplan.timing.limits import default_jerk_limits

        return default_jerk_limits(self.velocity_limits)

    def index(self, joint: str) -> int:
        """Index in ``q`` of the actuated joint named ``joint``."""
        if not isinstance(joint, str):
            raise InvalidInputError(f"a joint name must be a string, got {joint!r:.80}")
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise UnknownJointError(
                f"boom {self.name!r} has no actuated joint {joint!r}; "
                f"its joints are {', '.join(self.joint_names)}"
            ) from None

    def __repr__(self) -> str:
        where = f" from {self.source}" if self.source else ""
        joints = list(self.joint_names)
        return f"BoomModel({self.name!r}, joints={joints}, tip={self.tip_frame!r}{where})"

    # ------------------------------------------------------------- validation
    def check_configuration(self, q: Sequence[float] | np.ndarray, what: str = "q") -> np.ndarray:
        """Return ``q`` as a float array after checking its length, finiteness and limits.

        A joint up to :data:`LIMIT_TOLERANCE` outside a limit is accepted and put on
        the limit, so that the configuration returned is inside the limits exactly.

        Raises:
            InvalidInputError: naming the joint, value and limit at fault.
        """
        try:
            arr = None if np.iscomplexobj(q) else np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            arr = None
        if arr is None:
            raise InvalidInputError(
                f"{what} must be {self.nq} real joint angles in rad, got {q!r:.80}"
            )
        if arr.shape != (self.nq,):
            raise InvalidInputError(
                f"{what} must have {self.nq} joint angles ({', '.join(self.joint_names)}), "
                f"got shape {arr.shape}"
            )
        # The common case in one pass; else the loop below names the first joint at fault.
        if self._all_inside(arr):
            return np.clip(arr, self.lower, self.upper)  # a copy, inside the limits exactly
        for i, value in enumerate(arr):
            name = self.joint_names[i]
            if not np.isfinite(value):
                raise InvalidInputError(f"{what}: joint {name} is {value}")
            if value < self.lower[i] - LIMIT_TOLERANCE or value > self.upper[i] + LIMIT_TOLERANCE:
                raise InvalidInputError(
                    f"{what}: joint {name} = {np.degrees(value):.6g} deg is outside its limits "
                    f"[{np.degrees(self.lower[i]):.6g}, {np.degrees(self.upper[i]):.6g}] deg"
                )
        return np.clip(arr, self.lower, self.upper)  # a copy, inside the limits exactly

    def _all_inside(self, array: np.ndarray) -> bool:
        """Every value of ``array`` (rows of joint angles, rad) finite and within
        :data:`LIMIT_TOLERANCE` of its joint's limits (the checks' one-pass common case)."""
        inside = (array >= self.lower - LIMIT_TOLERANCE) & (array <= self.upper + LIMIT_TOLERANCE)
        return bool(inside.all() and np.isfinite(array).all())

    def check_configurations(self, qs: np.ndarray, what: str = "starts") -> np.ndarray:
        """:meth:`check_configuration` of each row of ``qs`` (shape (n, nq), rad) at once:
        the rows inside the limits, a copy.

        Raises:
            InvalidInputError: naming the first row (``what[k]``), joint and value at fault.
        """
        try:
            array = None if np.iscomplexobj(qs) else np.asarray(qs, dtype=float)
        except (TypeError, ValueError):
            array = None
        if (
            array is not None
            and array.ndim == 2
            and array.shape[1] == self.nq
            and self._all_inside(array)
        ):
            return np.clip(array, self.lower, self.upper)
        if array is None or array.ndim != 2:
            got = f"{qs!r:.80}" if array is None else f"shape {array.shape}"
            raise InvalidInputError(
                f"{what} must be configurations of {self.nq} joint angles in rad, one per "
                f"row, got {got}"
            )
        return np.array([self.check_configuration(q, f"{what}[{k}]") for k, q in enumerate(array)])

    def _joint_vector(self, value: Any, what: str = "q") -> np.ndarray:
        """``value`` as a float vector of nq entries (one per joint); no limit check.

        The kinematics are called at every Newton iteration: a float64 array of the
        right shape passes as it is; anything else is converted and checked, so that
        Pinocchio never sees a malformed argument (it raises Boost.Python errors).
        """
        if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (self.nq,):
            return value
        arr = finite_array(what, value)
        if arr.shape != (self.nq,):
            raise InvalidInputError(
                f"{what} must have {self.nq} values ({', '.join(self.joint_names)}), "
                f"got shape {arr.shape}"
            )
        return arr

    def within_limits(self, q: np.ndarray, tolerance: float = LIMIT_TOLERANCE) -> bool:
        """True when every joint of ``q`` is within its limits (± ``tolerance`` rad)."""
        q = self._joint_vector(q)
        return bool(np.all(q >= self.lower - tolerance) and np.all(q <= self.upper + tolerance))

    # -------------------------------------------------------------- kinematics
    def tip_position(self, q: np.ndarray) -> np.ndarray:
        """Tip position in the world frame, m, shape (3,)."""
        q = self._joint_vector(q)
        pin.forwardKinematics(self._model, self._data, q)
        return pin.updateFramePlacement(self._model, self._data, self._tip_id).translation.copy()

    def position_jacobian(self, q: np.ndarray) -> np.ndarray:
        """World-aligned Jacobian of the tip position, m/rad, shape (3, nq)."""
        return self.tip_kinematics(q)[1]

    def tip_kinematics(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tip position (3,) and its world-aligned Jacobian (3, nq) from one FK pass.

        This is the call the Newton iterations make: one forward-kinematics pass
        serves both the error ΔP of eq. (7) and the Jacobian J(Θ) of eq. (3).
        """
        q = self._joint_vector(q)
        model, data, tip = self._model, self._data, self._tip_id
        pin.computeJointJacobians(model, data, q)  # FK and every joint's Jacobian, one pass
        # The translation lives in data (copied out); the 6 × n frame Jacobian is a new
        # array, of which the position rows are returned as a view rather than copied.
        position = pin.updateFramePlacement(model, data, tip).translation.copy()
        return position, pin.getFrameJacobian(model, data, tip, pin.LOCAL_WORLD_ALIGNED)[:3]

    # --------------------------------------------------------- section capsules
    @property
    def section_radii(self) -> np.ndarray:
        """Radius of each boom section's capsule, m, base to tip (URDF collision cylinder,
        else :data:`boomplan.model.sections.DEFAULT_SECTION_RADIUS`)."""
        return self._section_radii

    @property
    def section_frames(self) -> SectionFrames:
        """The joints and tip frame that bound the sections (for per-call kinematics)."""
        return self._sections

    def section_segments(self, q: np.ndarray) -> np.ndarray:
        """World end points of each boom section's axis at ``q``, m, shape (n_sections, 2, 3).

        Section i runs from boom joint i to boom joint i+1 (the last to the tip frame).
        """
        data = self._model.createData()  # per call: safe from several threads
        pin.forwardKinematics(self._model, data, np.asarray(q, dtype=float))
        return self._sections.segments(self._model, data)

    # ---------------------------------------------------------------- dynamics
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space mass matrix M(q) from CRBA, kg·m², symmetric (nq, nq)."""
        # CRBA fills the upper triangle only; the lower is mirrored from it in place
        # (two triu copies and a sum took ~10x as long: awni-smooth and E1 call this per
        # sub-trajectory).
        matrix = pin.crba(self._model, self._data, self._joint_vector(q)).copy()
        below, above = _mirror_indices(self.nq)
        flat = matrix.reshape(-1)  # a view: the copy is C-contiguous
        flat[below] = flat[above]
        return matrix

    def joint_torques(
        self, q: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray
    ) -> np.ndarray:
        """Inverse dynamics τ = M(q)a + C(q, v)v + g(q) from RNEA, N·m, shape (nq,).

        Gravity is the URDF world's, −9.81 m/s² along z.
        """
        q = self._joint_vector(q)
        velocity = self._joint_vector(velocity, "velocity")
        acceleration = self._joint_vector(acceleration, "acceleration")
        return pin.rnea(self._model, self._data, q, velocity, acceleration).copy()

    def mass_matrix_diagonals(self, q: np.ndarray) -> np.ndarray:
        """The diagonal of :meth:`mass_matrix` at K configurations: (K, nq) in, kg·m² (K, nq) out.

        The same CRBA, row by row, with the argument checked once for all rows (E1 of
        the composite inertias reads one per sub-trajectory).
        """
        (rows,) = self._state_rows(("q", q))
        model, data = self._model, self._data
        out = np.empty(rows.shape)
        for k, x in enumerate(rows):
            out[k] = pin.crba(model, data, x).diagonal()
        return out

    def _state_rows(self, *named: tuple[str, Any]) -> list[np.ndarray]:
        """Finite (K, nq) float arrays of equal shape, one per (name, value), checked."""
        rows = [finite_array(what, value) for what, value in named]
        for (what, _), arr in zip(named, rows, strict=True):
            if arr.ndim != 2 or arr.shape[1] != self.nq or arr.shape != rows[0].shape:
                raise InvalidInputError(
                    f"{what} must have shape (K, {self.nq}) like q (one row per state, "
                    f"{', '.join(self.joint_names)}), got shape {arr.shape}"
                )
        return rows

    def joint_torques_many(
        self, q: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray
    ) -> np.ndarray:
        """:meth:`joint_torques` at K states at once: (K, nq) arrays in, N·m (K, nq) out.

        The same RNEA, row by row, with the arguments checked once for all rows.
        """
        rows = self._state_rows(("q", q), ("velocity", velocity), ("acceleration", acceleration))
        model, data = self._model, self._data
        out = np.empty(rows[0].shape)
        for k, (x, v, a) in enumerate(zip(*rows, strict=True)):
            out[k] = pin.rnea(model, data, x, v, a)
        return out

    def gravity_torques(self, q: np.ndarray) -> np.ndarray:
        """Joint torques that hold the boom still at ``q``, N·m, shape (nq,)."""
        q = self._joint_vector(q)
        return pin.computeGeneralizedGravity(self._model, self._data, q).copy()

    # ----------------------------------------------------------- degree edges
    def q_from_degrees(
        self,
        slew: float | None = 0.0,
        boom: Sequence[float] | None = None,
        **by_name: float,
    ) -> np.ndarray:
        """Build a configuration (rad) from angles in degrees.

        Args:
            slew: Slew angle in degrees (ignored, and must be 0 or None, if the
                boom has no slew joint).
            boom: Boom joint angles in degrees, base to tip (the paper's Θ).
            **by_name: Angles in degrees by joint name, overriding the above.

        Returns:
            q in radians, checked against the joint limits.
        """
        q = np.zeros(self.nq)
        if boom is not None:
            values = finite_array("boom angles", boom)
            if values.shape != (len(self.boom_indices),):
                raise InvalidInputError(
                    f"boom angles: expected {len(self.boom_indices)} values "
                    f"({', '.join(self.boom_joint_names)}), got {values.size}"
                )
            q[list(self.boom_indices)] = np.radians(values)
        if self.slew_index is not None and slew is not None:
            q[self.slew_index] = np.radians(finite_array("slew", slew, ()))
        elif self.slew_index is None and slew not in (None, 0, 0.0):
            raise InvalidInputError(f"boom {self.name!r} has no slew joint; got slew={slew}")
        for name, value in by_name.items():
            q[self.index(name)] = np.radians(finite_array(name, value, ()))
        return self.check_configuration(q)

    def q_from_degrees_vector(self, degrees: Sequence[float]) -> np.ndarray:
        """Configuration (rad) from a full vector of angles in degrees, in ``q`` order."""
        arr = finite_array("angles in degrees", degrees)
        if arr.shape != (self.nq,):
            raise InvalidInputError(
                f"expected {self.nq} angles in degrees ({', '.join(self.joint_names)}), "
                f"got {arr.size}"
            )
        return self.check_configuration(np.radians(arr))

    def to_degrees(self, q: np.ndarray) -> dict[str, float]:
        """Joint angles of ``q`` in degrees, by joint name."""
        q = self._joint_vector(q)
        return {name: float(np.degrees(v)) for name, v in zip(self.joint_names, q, strict=True)}

    def limits_degrees(self) -> Mapping[str, tuple[float, float]]:
        """Joint limits in degrees, by joint name."""
        return {
            name: (float(np.degrees(lo)), float(np.degrees(hi)))
            for name, lo, hi in zip(self.joint_names, self.lower, self.upper, strict=True)
        }


def _inertia_about_own_axes(model: pin.Model) -> np.ndarray:
    """Moment of inertia of the body carried by each joint about that joint's axis."""
    data = model.createData()
    q = pin.neutral(model)
    values = []
    for joint_id in range(1, model.njoints):
        body = model.inertias[joint_id]
        # A revolute joint's Jacobian column in its own frame is (0, axis): no lever arm.
        column = pin.computeJointJacobian(model, data, q, joint_id)[:, model.joints[joint_id].idx_v]
        axis = column[3:] / np.linalg.norm(column[3:])
        c = body.lever
        about_joint = body.inertia + body.mass * (c.dot(c) * np.eye(3) - np.outer(c, c))
        values.append(float(axis @ about_joint @ axis))
    return np.array(values)


def bundled_urdf(name: str) -> Path:
    """Path of a bundled URDF (``"pump_boom_6"`` or ``"pump_boom_5"``).

    Looks inside the installed package first, then in the source tree's
    top-level ``urdf/`` folder (editable installs and checkouts).
    """
    if not isinstance(name, str):
        raise InvalidInputError(f"a bundled boom is named by a string, got {name!r:.80}")
    filename = name if name.endswith(".urdf") else f"{name}.urdf"
    candidates = [
        Path(str(resources.files("boomplan") / "urdf" / filename)),
        Path(__file__).resolve().parents[3] / "urdf" / filename,
    ]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    raise InvalidInputError(
        f"no bundled boom {name!r}; bundled booms are pump_boom_6 and pump_boom_5"
    )


def load_boom(
    path: str | os.PathLike[str],
    tip: str = "tip",
    slew: str | None = "slew",
    locked_joints: LockedJoints | None = None,
) -> BoomModel:
    """Load a boom from a URDF file.

    Args:
        path: URDF file.
        tip: Name of the frame (link) whose origin is planned.
        slew: Name of the slewing joint, or None if the boom has none.
        locked_joints: Joints to fix at a value before planning, rad (revolute,
            continuous) or m (prismatic); they may be of any of these types.

    Raises:
        BoomFileError: the file is missing, unreadable, or not a valid URDF.
        BoomModelError: the URDF loads but cannot be planned with (joint
            types, limits, masses, unknown tip or slew).
        InvalidInputError: ``path`` is not a path (URDF text: use
            :func:`load_boom_xml`; a ``pin.Model``: :meth:`BoomModel.from_pinocchio`).
    """
    path = _as_path(path)
    locked = check_locked_joints(locked_joints)
    data = read_urdf_file(path)
    model = build_pinocchio_model_from_text(data, path, locked)
    return BoomModel._locked(model, tip, slew, path, data.decode("utf-8"), locked)


def load_boom_xml(
    text: str | bytes,
    tip: str = "tip",
    slew: str | None = "slew",
    locked_joints: LockedJoints | None = None,
) -> BoomModel:
    """Load a boom from URDF text, with every check of :func:`load_boom`.

    Errors name the line of the text at fault (``<URDF text>:LINE: ...``).
    Arguments as :func:`load_boom`.
    """
    if not isinstance(text, str | bytes | bytearray):
        raise InvalidInputError(
            f"load_boom_xml takes the URDF as text (str or bytes), got {type(text).__name__}"
        )
    locked = check_locked_joints(locked_joints)
    model = build_pinocchio_model_from_text(text, None, locked)
    decoded = text if isinstance(text, str) else bytes(text).decode("utf-8")
    return BoomModel._locked(model, tip, slew, None, decoded, locked)


def _looks_like_xml(value: str | bytes | bytearray) -> bool:
    """True for URDF text passed where a path belongs (a file name may contain '<')."""
    head = value[:4096] if isinstance(value, str) else bytes(value[:4096]).decode(errors="replace")
    return head.lstrip().startswith("<") or ("<" in head and "\n" in head)


def _as_path(path: object) -> Path:
    """``path`` as a Path, or a short error saying what to call instead."""
    if isinstance(path, str | bytes | bytearray) and _looks_like_xml(path):
        raise InvalidInputError(
            f"load_boom takes a file path; this looks like URDF text ({len(path)} characters): "
            "use boomplan.load_boom_xml(text, tip=..., slew=...)"
        )
    if isinstance(path, pin.Model):
        raise InvalidInputError(
            "load_boom takes a file path, not a pinocchio.Model: use "
            "boomplan.BoomModel.from_pinocchio(model, tip=..., slew=...)"
        )
    if not isinstance(path, str | os.PathLike):
        raise InvalidInputError(
            f"load_boom takes a URDF file path (str or os.PathLike), got {type(path).__name__}"
            " (URDF text: boomplan.load_boom_xml; a pinocchio.Model: BoomModel.from_pinocchio)"
        )
    return Path(path)


def paper_boom() -> BoomModel:
    """The 6-section boom of Liu et al. (2023), reconstructed (``urdf/pump_boom_6.urdf``)."""
    return load_boom(bundled_urdf("pump_boom_6"))


def second_boom() -> BoomModel:
    """A 5-section, 42 m boom with a turret offset (``urdf/pump_boom_5.urdf``)."""
    return load_boom(bundled_urdf("pump_boom_5"))
