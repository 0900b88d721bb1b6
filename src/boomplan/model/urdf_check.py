"""Checks a URDF before and after Pinocchio parses it.

Pinocchio's parser (urdfdom) reports most faults only as "does not contain a
valid URDF model", prints the detail on the C-level stderr, and accepts some
documents the planner cannot use (prismatic joints, mimic joints, negative
masses, zero axes, "infinity" or "1,5" as a mass), and crashes the process on
others (a long chain overflows its recursive reader; see :data:`MAX_JOINTS`).
So the text is read here first, with Python's expat parser (which keeps line
numbers and refuses entity expansion), and every fault is raised as a
:class:`~boomplan.errors.BoomFileError` naming the file, line and element.
Only a document that passes is handed to Pinocchio; the model it builds is
then checked by :func:`check_model` (joint kinds, serial chain, tip, slew).
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from collections.abc import Collection
from pathlib import Path
from xml.parsers import expat

import numpy as np
import pinocchio as pin

from boomplan.errors import BoomFileError, BoomModelError, UnknownFrameError, UnknownJointError
from boomplan.tolerances import (
    MIN_AXIS_NORM,
    PRINCIPAL_MOMENT_ROUNDING,
    SLEW_VERTICAL_TOLERANCE,
    UNIT_AXIS_TOLERANCE,
)

__all__ = [
    "MAX_ELEMENT_DEPTH",
    "MAX_JOINTS",
    "MAX_MAGNITUDE",
    "MAX_URDF_BYTES",
    "build_pinocchio_model",
    "build_pinocchio_model_from_text",
    "check_model",
    "check_urdf_text",
    "read_urdf_file",
]

#: Largest URDF accepted, in bytes. A boom needs a few kB; this bounds memory and time.
MAX_URDF_BYTES = 8 * 1024 * 1024

#: Most <joint> elements accepted. Pinocchio 4.1 cannot take long chains:
#: its URDF reader recurses once per link (pinocchio::urdf::details::parseTree),
#: and a chain of ~3,700 links overflows an 8 MiB stack (~200 links a 256 kiB
#: thread stack), killing the process with SIGSEGV; and its Data takes memory
#: growing as the cube of the chain length (68 MiB at 100 joints, 1.7 GiB at
#: 300, so a 1,000-joint file of 300 kB gets the process killed for memory).
#: A boom has fewer than 30 joints; 64 keep Data below 20 MiB.
MAX_JOINTS = 64

#: Deepest element nesting accepted (a URDF needs 5 levels; tinyxml2 stops at 500).
MAX_ELEMENT_DEPTH = 32

#: Largest magnitude of a length (m), mass (kg), inertia (kg·m²) or limit (rad).
#: A boom's are below 1e7; beyond this, products in the dynamics overflow.
MAX_MAGNITUDE = 1e9

# MIN_AXIS_NORM (the shortest joint axis accepted) and the other tolerances of the
# model checks: boomplan.tolerances.

#: Joint types the planner can drive: a revolute joint with finite limits, or fixed.
_PLANNABLE_JOINT_TYPES = {"revolute", "fixed"}

#: Joint types that can be locked at a value (``locked_joints``): one degree of freedom.
_LOCKABLE_JOINT_TYPES = {"revolute", "continuous", "prismatic"}

#: Joint types urdfdom knows (others are refused by it, with a vaguer message).
_URDF_JOINT_TYPES = {"revolute", "continuous", "prismatic", "fixed", "floating", "planar"}

#: Numeric attributes checked, by element: how many numbers, and whether the
#: magnitude cap applies (angles of an rpy and the unused effort/velocity are
#: only required to be finite).
_NUMERIC_ATTRIBUTES: dict[str, dict[str, tuple[int, bool]]] = {
    "origin": {"xyz": (3, True), "rpy": (3, False)},
    "axis": {"xyz": (3, True)},
    "mass": {"value": (1, True)},
    "inertia": {k: (1, True) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")},
    "limit": {"lower": (1, True), "upper": (1, True), "effort": (1, False), "velocity": (1, False)},
}

_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")

#: A decimal number as urdfdom reads it (Python's float() also takes "1_0",
#: non-ASCII digits and surrounding blanks, which urdfdom refuses or misreads).
_DECIMAL = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", re.ASCII)

#: Words float() reads as NaN or infinity; refused as "not finite" (not "not a number").
_NON_FINITE = re.compile(r"[-+]?(?:nan|inf|infinity)", re.IGNORECASE)


class _Reader:
    """Expat handlers that collect the facts the checks need, with line numbers."""

    def __init__(self, parser: expat.XMLParserType, source: Path | None) -> None:
        self.parser = parser
        self.source = source
        self.stack: list[str] = []
        self.root: str | None = None
        self.robot_name: str | None = None
        self.joints: list[dict] = []
        self.links: list[dict] = []

    def fail(self, message: str) -> BoomFileError:
        return BoomFileError(message, self.source, self.parser.CurrentLineNumber)

    def start(self, tag: str, attrs: dict[str, str]) -> None:
        line = self.parser.CurrentLineNumber
        if self.root is None:
            self.root = tag
            if tag != "robot":
                raise self.fail(f"root element is <{tag}>, a URDF needs <robot>")
            self.robot_name = attrs.get("name")
        parent = self.stack[-1] if self.stack else None
        self.stack.append(tag)
        if len(self.stack) > MAX_ELEMENT_DEPTH:
            raise self.fail(f"elements nested deeper than {MAX_ELEMENT_DEPTH} levels")
        numbers = {
            name: self._numbers(tag, name, attrs[name], count, capped)
            for name, (count, capped) in _NUMERIC_ATTRIBUTES.get(tag, {}).items()
            if name in attrs
        }
        joint = self.joints[-1] if self.joints and parent == "joint" else None
        if tag == "joint" and parent == "robot":
            if len(self.joints) == MAX_JOINTS:
                raise self.fail(
                    f"more than {MAX_JOINTS} joints; boomplan plans booms, not arbitrarily "
                    "long chains (Pinocchio's parser and data do not scale to them)"
                )
            self.joints.append({"name": attrs.get("name"), "type": attrs.get("type"), "line": line})
        elif tag == "link" and parent == "robot":
            self.links.append({"name": attrs.get("name"), "line": line})
        elif joint is not None and tag in ("parent", "child"):
            joint[tag] = (attrs.get("link"), line)
        elif joint is not None and tag == "limit":
            joint["limit"] = (numbers.get("lower"), numbers.get("upper"), line)
            for name in ("effort", "velocity"):  # urdfdom requires both, Pinocchio >= 0
                if name not in numbers:
                    raise self.fail(f"joint {joint['name']!r}: <limit> has no {name}")
                if numbers[name][0] < 0:
                    raise self.fail(
                        f"joint {joint['name']!r}: <limit {name}='{attrs[name]}'> is negative"
                    )
        elif joint is not None and tag == "axis" and "xyz" in numbers:
            joint["axis"] = (numbers["xyz"], line)
        elif joint is not None and tag == "mimic":
            joint["mimic"] = line
        elif tag == "inertial" and parent == "link" and self.links:
            self.links[-1]["inertial"] = line
        elif tag == "mass" and parent == "inertial" and self.links:
            if "value" not in numbers:
                raise self.fail(f"link {self.links[-1]['name']!r}: <mass> has no value")
            self.links[-1]["mass"] = (numbers["value"][0], line)
        elif tag == "inertia" and parent == "inertial" and self.links:
            missing = [k for k in _INERTIA_KEYS if k not in numbers]
            if missing:
                raise self.fail(
                    f"link {self.links[-1]['name']!r}: <inertia> has no {', '.join(missing)}"
                )
            values = [numbers[k][0] for k in _INERTIA_KEYS]
            self.links[-1]["inertia"] = (values, line)

    def end(self, tag: str) -> None:
        self.stack.pop()

    def _numbers(self, tag: str, name: str, text: str, count: int, capped: bool) -> list[float]:
        tokens = text.split(" ") if count > 1 else [text]
        tokens = [token for token in tokens if token] if count > 1 else tokens
        if not all(_DECIMAL.fullmatch(t) or _NON_FINITE.fullmatch(t) for t in tokens):
            if count == 1 and len(text.split()) > 1:
                raise self.fail(f"<{tag} {name}={text!r}>: expected one number")
            raise self.fail(f"<{tag} {name}={text!r}>: not a number")
        values = [float(token) for token in tokens]
        if len(values) != count:
            wanted = "one number" if count == 1 else f"{count} numbers"
            raise self.fail(f"<{tag} {name}={text!r}>: expected {wanted}, got {len(values)}")
        if not all(math.isfinite(v) for v in values):
            raise self.fail(f"<{tag} {name}={text!r}>: numbers must be finite")
        if capped and max(abs(v) for v in values) > MAX_MAGNITUDE:
            raise self.fail(
                f"<{tag} {name}={text!r}>: beyond the plausible magnitude {MAX_MAGNITUDE:g} "
                "(SI units: m, kg, kg m^2, rad)"
            )
        return values

    @staticmethod
    def refuse_entities(*args: object) -> None:
        raise _EntityRefusedError


class _EntityRefusedError(Exception):
    pass


def _decode(data: bytes, source: Path | None) -> str:
    """``data`` as UTF-8 text (what Pinocchio's parser reads), or a BoomFileError with the line."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        byte = data[error.start : error.start + 1].hex()
        raise BoomFileError(
            f"not UTF-8 text (byte 0x{byte}: {error.reason}); boomplan reads URDF files as UTF-8",
            source,
            line,
        ) from None


def check_urdf_text(
    text: str | bytes, source: Path | None = None, locked: Collection[str] = ()
) -> str:
    """Raise :class:`BoomFileError` unless ``text`` is a URDF boomplan can plan with.

    Checks the size and the UTF-8 encoding, well-formed XML (with the line of
    the first fault), a named ``<robot>`` root, no DTD or entity declarations
    (which URDF never needs and which "billion laughs" documents abuse), the
    nesting depth and number of joints (see :data:`MAX_JOINTS`), finite numbers
    of the right count and a plausible magnitude, named and unique links and
    joints, plannable joint types without ``<mimic>``, finite ordered limits on
    every revolute joint, non-vanishing axes, one tree of links (every joint's
    parent and child exist, one parent per link, one root), positive masses and
    physically consistent inertias (positive definite, triangle inequality).
    A link may weigh nothing (a frame of a CAD export, a tool flange) unless it
    is the body a movable joint carries, with nothing of positive mass fixed to
    it. Joints named in ``locked`` (to be fixed by :func:`boomplan.model.locking.lock_joints`)
    may be of any one-degree-of-freedom type.

    Returns:
        The document as text, ready for Pinocchio.
    """
    data = text.encode() if isinstance(text, str) else bytes(text)
    size = len(data)
    if size > MAX_URDF_BYTES:
        raise BoomFileError(_too_large(size), source)
    if size == 0 or not data.strip():
        raise BoomFileError("file is empty", source)
    decoded = text if isinstance(text, str) else _decode(data, source)
    parser = expat.ParserCreate()
    reader = _Reader(parser, source)
    parser.StartElementHandler = reader.start
    parser.EndElementHandler = reader.end
    parser.StartDoctypeDeclHandler = reader.refuse_entities
    parser.EntityDeclHandler = reader.refuse_entities
    try:
        parser.Parse(decoded, True)
    except _EntityRefusedError:
        raise BoomFileError(
            "DOCTYPE or entity declarations are not allowed in a URDF",
            source,
            parser.CurrentLineNumber,
        ) from None
    except expat.ExpatError as error:
        raise BoomFileError(
            f"not well-formed XML: {expat.errors.messages[error.code]}", source, error.lineno
        ) from None
    if reader.root is None:
        raise BoomFileError("no XML element found", source)
    if not reader.robot_name:
        raise BoomFileError(
            "<robot> has no name", source, 1 + decoded[: decoded.find("<robot")].count("\n")
        )
    if not reader.joints:
        raise BoomFileError("<robot> has no joints", source)
    _check_names(reader.links, "link", source)
    _check_names(reader.joints, "joint", source)
    locked = frozenset(locked)
    for joint in reader.joints:
        _check_joint(joint, source, joint["name"] in locked)
    _check_tree(reader.links, reader.joints, source)
    _check_moving_bodies(reader.links, reader.joints, source, locked)
    for link in reader.links:
        _check_link(link, source)
    return decoded


def _too_large(size: int) -> str:
    return (
        f"file is {size} bytes, larger than the {MAX_URDF_BYTES // 2**20} MiB limit "
        f"({MAX_URDF_BYTES} bytes)"
    )


def _check_names(elements: list[dict], kind: str, source: Path | None) -> None:
    seen: dict[str, int] = {}
    for element in elements:
        name, line = element["name"], element["line"]
        if not name:
            raise BoomFileError(f"{kind} without a name", source, line)
        if name in seen:
            raise BoomFileError(
                f"duplicate {kind} name {name!r} (first at line {seen[name]})", source, line
            )
        seen[name] = line


def _check_joint(joint: dict, source: Path | None, locked: bool = False) -> None:
    name, kind, line = joint["name"], joint["type"], joint["line"]
    if kind is None:
        raise BoomFileError(f"joint {name!r} has no type", source, line)
    if locked and kind not in _LOCKABLE_JOINT_TYPES:
        raise BoomFileError(
            f"joint {name!r} is of type {kind!r}; boomplan locks joints of one degree of "
            f"freedom ({', '.join(sorted(_LOCKABLE_JOINT_TYPES))})",
            source,
            line,
        )
    if not locked and kind not in _PLANNABLE_JOINT_TYPES:
        hint = " (a continuous joint has no limits; declare it revolute with limits)"
        known = "" if kind in _URDF_JOINT_TYPES else " (not a URDF joint type)"
        raise BoomFileError(
            f"joint {name!r} is of type {kind!r}{known}; boomplan plans revolute joints with "
            "limits" + (hint if kind == "continuous" else ""),
            source,
            line,
        )
    if "mimic" in joint and not locked:
        raise BoomFileError(
            f"joint {name!r} has a <mimic> element; boomplan drives every joint on its own "
            "and would plan it as an independent joint",
            source,
            joint["mimic"],
        )
    for end in ("parent", "child"):
        if end not in joint or not joint[end][0]:
            raise BoomFileError(
                f"joint {name!r} has no <{end} link=...> element",
                source,
                joint.get(end, (0, line))[1],
            )
    if kind == "revolute":
        if "limit" not in joint:
            raise BoomFileError(f"revolute joint {name!r} has no <limit>", source, line)
        lower, upper, limit_line = joint["limit"]
        if lower is None or upper is None:
            raise BoomFileError(
                f"joint {name!r}: <limit> needs both lower and upper", source, limit_line
            )
        lo, hi = lower[0], upper[0]
        if not lo < hi:
            raise BoomFileError(
                f"joint {name!r}: lower limit {lo} is not below upper limit {hi}",
                source,
                limit_line,
            )
        if "axis" in joint:
            axis, axis_line = joint["axis"]
            if math.hypot(*axis) < MIN_AXIS_NORM:
                raise BoomFileError(
                    f"joint {name!r}: axis ({' '.join(f'{v:g}' for v in axis)}) has (nearly) "
                    "zero length",
                    source,
                    axis_line,
                )


def _check_tree(links: list[dict], joints: list[dict], source: Path | None) -> None:
    """One tree: every joint joins two declared links, each link has at most one parent."""
    link_line = {link["name"]: link["line"] for link in links}
    parent_of: dict[str, str] = {}
    children: dict[str, list[str]] = {name: [] for name in link_line}
    for joint in joints:
        name = joint["name"]
        for end in ("parent", "child"):
            link, line = joint[end]
            if link not in link_line:
                raise BoomFileError(
                    f"joint {name!r}: {end} link {link!r} is not declared", source, line
                )
        parent, child = joint["parent"][0], joint["child"][0]
        if child in parent_of:
            raise BoomFileError(
                f"link {child!r} gets a second parent from joint {name!r} (it is already the "
                f"child of joint {parent_of[child]!r}); a boom is a tree of links",
                source,
                joint["child"][1],
            )
        parent_of[child] = name
        children[parent].append(child)
    roots = [name for name in link_line if name not in parent_of]
    if len(roots) != 1:
        named = ", ".join(f"{r!r} (line {link_line[r]})" for r in roots) or "none"
        raise BoomFileError(
            f"the links must form one tree with one root link; root links found: {named}",
            source,
        )
    reached, pending = set(), [roots[0]]
    while pending:
        link = pending.pop()
        reached.add(link)
        pending.extend(children[link])
    stray = [name for name in link_line if name not in reached]
    if stray:
        raise BoomFileError(
            f"links {', '.join(map(repr, stray))} form a loop not connected to the root "
            f"{roots[0]!r}",
            source,
            link_line[stray[0]],
        )


def _check_moving_bodies(
    links: list[dict], joints: list[dict], source: Path | None, locked: frozenset[str]
) -> None:
    """The body each movable joint carries (its child link and the links fixed to it) has mass.

    Zero-mass links are accepted elsewhere (the root, frames fixed to a massive
    link); a movable joint whose whole body weighs nothing would have no
    dynamics (eq. 16's J_i, CRBA, RNEA). Links without ``<inertial>`` are left to
    :func:`check_model`, which names the joint.
    """
    by_name = {link["name"]: link for link in links}
    rigid: dict[str, list[str]] = {}
    movable = []
    for joint in joints:
        if joint["type"] == "fixed" or joint["name"] in locked:
            rigid.setdefault(joint["parent"][0], []).append(joint["child"][0])
        else:
            movable.append(joint)
    for joint in movable:
        child = by_name[joint["child"][0]]
        if "mass" not in child or child["mass"][0] < 0:  # negative: _check_link says so
            continue
        body, pending = [], [child["name"]]
        while pending:
            name = pending.pop()
            body.append(name)
            pending.extend(rigid.get(name, []))
        if sum(by_name[name].get("mass", (0.0, 0))[0] for name in body) > 0:
            continue
        fixed = f" ({', '.join(map(repr, body[1:]))} weigh nothing)" if len(body) > 1 else ""
        raise BoomFileError(
            f"link {child['name']!r}: mass {child['mass'][0]} kg must be positive: joint "
            f"{joint['name']!r} moves it and no link of positive mass is fixed to it{fixed}",
            source,
            child["mass"][1],
        )


def _check_link(link: dict, source: Path | None) -> None:
    name = link["name"]
    for part in ("mass", "inertia"):
        if "inertial" in link and part not in link:
            raise BoomFileError(
                f"link {name!r}: <inertial> has no <{part}>", source, link["inertial"]
            )
    if "mass" in link:
        mass, line = link["mass"]
        if mass < 0:
            raise BoomFileError(
                f"link {name!r}: mass {mass} kg must be positive (or 0 for a link that only "
                "marks a frame)",
                source,
                line,
            )
        if mass == 0:
            # A massless frame link (ee_link, tool0 of CAD exports): no inertia either.
            values, inertia_line = link.get("inertia", ([0.0] * 6, line))
            if any(values):
                raise BoomFileError(
                    f"link {name!r}: mass 0 kg with a non-zero inertia tensor; a massless "
                    "link has no inertia",
                    source,
                    inertia_line,
                )
            return
    if "inertia" in link:
        (ixx, ixy, ixz, iyy, iyz, izz), line = link["inertia"]
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        principal = np.linalg.eigvalsh(tensor)
        if principal.min() <= 0.0:
            raise BoomFileError(
                f"link {name!r}: inertia tensor (ixx={ixx}, iyy={iyy}, izz={izz}, ...) "
                "must be positive definite",
                source,
                line,
            )
        # A real body's principal moments obey I1 + I2 >= I3 (equality: a flat plate).
        if principal[0] + principal[1] < principal[2] * (1.0 - PRINCIPAL_MOMENT_ROUNDING):
            raise BoomFileError(
                f"link {name!r}: inertia tensor (ixx={ixx}, iyy={iyy}, izz={izz}, ...) breaks "
                f"the triangle inequality of principal moments ({principal[0]:.6g} + "
                f"{principal[1]:.6g} < {principal[2]:.6g}); no rigid body has it",
                source,
                line,
            )


#: Seconds allowed to the child process that re-parses a refused URDF for urdfdom's detail.
PARSER_DETAIL_TIMEOUT = 60.0

#: The child's program: parse the URDF on stdin; urdfdom prints its detail on stderr.
_DETAIL_PROGRAM = "import sys, pinocchio; pinocchio.buildModelFromXML(sys.stdin.read())"


def _parser_detail(text: str) -> str:
    """What urdfdom prints on stderr for ``text``, read from a child process that parses it.

    urdfdom (inside Pinocchio) prints its diagnostics on the C-level stderr. Capturing
    them in-process means pointing file descriptor 2, which the whole process shares,
    at a temporary file: other threads' messages are lost meanwhile, and two loads at
    once can leave fd 2 on a deleted file. So the library never touches fd 2; only a
    document Pinocchio refused is parsed again in a child, whose stderr is its own.
    That costs an interpreter start and a Pinocchio import (about 1 s, against 2 ms
    for the in-process parse), paid on the error path only. "" if the child fails.
    """
    try:
        child = subprocess.run(
            [sys.executable, "-c", _DETAIL_PROGRAM],
            input=text.encode(),
            capture_output=True,
            timeout=PARSER_DETAIL_TIMEOUT,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return ""
    return child.stderr.decode(errors="replace")


def _error_lines(text: str) -> str:
    """urdfdom's "Error: ..." lines of ``text``, joined (not the child's Python traceback)."""
    return " ".join(
        s for s in (line.strip() for line in text.splitlines()) if s.startswith("Error")
    )


def build_pinocchio_model(path: Path, locked: Collection[str] = ()) -> pin.Model:
    """Read, check and parse the URDF at ``path`` into a Pinocchio model.

    Thread-safe: nothing process-wide (file descriptor 2, the cwd) is changed.
    """
    return build_pinocchio_model_from_text(read_urdf_file(path), path, locked)


def read_urdf_file(path: Path) -> bytes:
    """The bytes of the URDF at ``path`` (a regular file of at most :data:`MAX_URDF_BYTES`)."""
    try:
        if not path.exists():
            raise BoomFileError("no such file", path)
        if path.is_dir():
            raise BoomFileError("is a directory, not a URDF file", path)
        if not path.is_file():  # a FIFO or device would block or never end
            raise BoomFileError("is not a regular file", path)
        with path.open("rb") as handle:
            data = handle.read(MAX_URDF_BYTES + 1)
    except OSError as error:
        raise BoomFileError(f"cannot read: {error.strerror or error}", path) from None
    if len(data) > MAX_URDF_BYTES:
        raise BoomFileError(_too_large(path.stat().st_size), path)
    return data


def build_pinocchio_model_from_text(
    text: str | bytes, source: Path | None = None, locked: Collection[str] = ()
) -> pin.Model:
    """Check URDF ``text`` (:func:`check_urdf_text`) and parse it into a Pinocchio model.

    Args:
        text: The URDF document.
        source: The file it was read from, for error messages (None: text given
            directly; errors then say ``<URDF text>:LINE``).
        locked: Joints that will be locked (they may be prismatic or continuous).
    """
    checked = check_urdf_text(text, source, locked)
    try:
        return pin.buildModelFromXML(checked)
    except Exception as error:  # whatever the binding raises, the host must not crash
        failure = f"{type(error).__name__}: {error}"
    reason = _error_lines(_parser_detail(checked))
    raise BoomFileError(f"Pinocchio could not build a model: {reason or failure}", source)


def check_model(model: pin.Model, tip: str, slew: str | None, source: Path | None) -> None:
    """Raise :class:`BoomModelError` unless ``model`` can be planned with.

    Every actuated joint must be a one-degree-of-freedom revolute joint with
    finite limits and a non-vanishing axis, must carry a body of positive mass
    and must lie between the base and the tip (a serial chain); a 3-D tip
    position needs at least three of them. ``tip`` must be a frame and
    ``slew`` (if given) the first actuated joint, turning about the vertical.
    """
    where = f"{source}: " if source else ""
    if model.njoints < 2:
        raise BoomModelError(f"{where}model {model.name!r} has no actuated joint")
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        name = model.names[joint_id]
        kind = joint.shortname()
        revolute = kind.startswith("JointModelR") and not kind.startswith("JointModelRUB")
        if joint.nq != 1 or joint.nv != 1 or not revolute:
            raise BoomModelError(
                f"{where}joint {name!r} is a {kind}; boomplan plans revolute joints with limits"
            )
        lo = model.lowerPositionLimit[joint.idx_q]
        hi = model.upperPositionLimit[joint.idx_q]
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise BoomModelError(f"{where}joint {name!r} has invalid limits [{lo}, {hi}] rad")
        inertia = model.inertias[joint_id]
        if not (inertia.mass > 0 and np.all(np.isfinite(inertia.toDynamicParameters()))):
            raise BoomModelError(
                f"{where}joint {name!r} carries no mass; every actuated joint must move a "
                "link with a positive mass (needed for energy metrics and dynamics)"
            )
        if abs(np.linalg.norm(_world_axis(data, joint)) - 1.0) > UNIT_AXIS_TOLERANCE:
            raise BoomModelError(f"{where}joint {name!r} has no unit axis of rotation")
    if model.nq < 3:
        raise BoomModelError(
            f"{where}model {model.name!r} has {model.nq} actuated joint(s); following a 3-D tip "
            "path needs at least 3"
        )
    if not model.existFrame(tip):
        bodies = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
        listed = ", ".join(bodies[:12]) + (
            f", ... ({len(bodies)} in all)" if len(bodies) > 12 else ""
        )
        raise UnknownFrameError(
            f"{where}no frame {tip!r} in model {model.name!r}; links are {listed}"
        )
    named = [frame for frame in model.frames if frame.name == tip]
    if len(named) > 1:
        kinds = ", ".join(str(frame.type).rsplit(".", 1)[-1].lower() for frame in named)
        raise BoomModelError(
            f"{where}{len(named)} frames of model {model.name!r} are named {tip!r} ({kinds}); "
            "the tip frame's name must be unique (rename the joint or the link)"
        )
    chain = set(model.supports[named[0].parentJoint])
    for joint_id in range(1, model.njoints):
        if joint_id not in chain:
            raise BoomModelError(
                f"{where}joint {model.names[joint_id]!r} is not between the base and the tip "
                f"frame {tip!r}; boomplan plans serial chains"
            )
    if slew is not None:
        _check_slew(model, data, slew, where)


def _world_axis(data: pin.Data, joint: pin.JointModel) -> np.ndarray:
    """Axis of a revolute joint in the world frame, from its Jacobian column at ``data``."""
    # With a single degree of freedom the binding returns J as a vector: reshape it.
    return np.asarray(data.J).reshape(6, -1)[3:, joint.idx_v]


def _check_slew(model: pin.Model, data: pin.Data, slew: str, where: str) -> None:
    """The slew must be the first joint of the chain and turn about the world's vertical."""
    if not model.existJointName(slew):
        names = [model.names[i] for i in range(1, model.njoints)]
        raise UnknownJointError(
            f"{where}no slew joint {slew!r} in model {model.name!r} (joints: {', '.join(names)}); "
            "name the slewing joint, or pass slew=None for a boom without one"
        )
    joint_id = model.getJointId(slew)
    if model.parents[joint_id] != 0:
        raise BoomModelError(
            f"{where}joint {slew!r}, given as the slew, is carried by joint "
            f"{model.names[model.parents[joint_id]]!r}; the slew must be the first joint of the "
            "chain (or pass slew=None)"
        )
    axis = _world_axis(data, model.joints[joint_id])
    if abs(axis[2]) < 1.0 - SLEW_VERTICAL_TOLERANCE:
        raise BoomModelError(
            f"{where}joint {slew!r}, given as the slew, turns about "
            f"({axis[0]:.3g}, {axis[1]:.3g}, {axis[2]:.3g}) in the world frame, not the vertical "
            "(0, 0, 1); name the slewing joint, or pass slew=None for a boom without one"
        )
