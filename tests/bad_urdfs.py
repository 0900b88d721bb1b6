"""A catalogue of bad boom files: mutations of the bundled ``pump_boom_6.urdf``.

Each :class:`BadUrdf` builds the bytes of one faulty document and says which
error boomplan must raise, what its message must say and, where the fault sits
on one line, which line (found by searching the mutated text for the changed
fragment, not taken from boomplan's answer). The same catalogue feeds the unit
tests (``test_bad_boom_files.py``) and the probe of Pinocchio's own parser
(``benchmarks/probe_pinocchio_urdf.py``).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field

from boomplan import BoomFileError, BoomModelError, UnknownFrameError, UnknownJointError
from boomplan.model.boom import bundled_urdf
from boomplan.model.urdf_check import MAX_URDF_BYTES

__all__ = ["BAD_URDFS", "BASE_TEXT", "BadUrdf"]

#: The bundled 6-section boom, the document every mutation starts from.
BASE_TEXT = bundled_urdf("pump_boom_6").read_text()


@dataclass(frozen=True)
class BadUrdf:
    """One faulty boom file.

    Attributes:
        name: Test id.
        build: Returns the file's bytes.
        error: The BoomplanError subclass boomplan must raise.
        match: Regex the error message must contain (it names the fault).
        marker: A fragment of the mutated text on the faulty line; the error
            must name that line (None: no single line is at fault).
        load: Keyword arguments of ``load_boom`` (tip, slew).
    """

    name: str
    build: Callable[[], bytes]
    error: type[Exception]
    match: str
    marker: str | None = None
    load: dict = field(default_factory=dict)

    def expected_line(self, data: bytes) -> int | None:
        """1-based line of ``marker`` in ``data``, or None."""
        if self.marker is None:
            return None
        text = data.decode("utf-8", errors="replace")
        position = text.find(self.marker)
        assert position >= 0, f"{self.name}: marker {self.marker!r} not in the document"
        return text.count("\n", 0, position) + 1


def _sub(old: str, new: str, text: str = BASE_TEXT) -> bytes:
    """``text`` with the first ``old`` replaced by ``new`` (which must occur)."""
    assert old in text, old
    return text.replace(old, new, 1).encode()


def _joint_block(name: str) -> str:
    match = re.search(rf'  <joint name="{name}".*?</joint>\n', BASE_TEXT, re.S)
    assert match is not None
    return match.group(0)


def _link_block(name: str) -> str:
    match = re.search(rf'  <link name="{name}">.*?</link>\n', BASE_TEXT, re.S)
    assert match is not None
    return match.group(0)


def _in_joint(joint: str, old: str, new: str) -> bytes:
    """Replace ``old`` by ``new`` inside joint ``joint``'s block only."""
    block = _joint_block(joint)
    assert old in block, (joint, old)
    return _sub(block, block.replace(old, new, 1))


def _in_link(link: str, old: str, new: str) -> bytes:
    block = _link_block(link)
    assert old in block, (link, old)
    return _sub(block, block.replace(old, new, 1))


def _before_end(extra: str) -> bytes:
    return _sub("</robot>", extra + "</robot>")


_BOOM3_LIMIT = '<limit lower="0" upper="3.1415926535897931"'
_LINK3_MASS = '<mass value="2354"/>'
_LINK3_INERTIA = 'ixx="2.354" ixy="0" ixz="0" iyy="22459.1216667" iyz="0" izz="22459.1216667"'

_BILLION_LAUGHS = (
    '<?xml version="1.0"?>\n'
    "<!DOCTYPE lolz [\n"
    '  <!ENTITY lol "lol">\n'
    + "".join(
        f'  <!ENTITY lol{i} "{("&lol" + (str(i - 1) if i > 1 else "") + ";") * 10}">\n'
        for i in range(1, 10)
    )
    + "]>\n"
    '<robot name="lolz"><link name="&lol9;"/></robot>\n'
)

_EXTERNAL_ENTITY = (
    '<?xml version="1.0"?>\n'
    '<!DOCTYPE robot [<!ENTITY secret SYSTEM "file:///etc/passwd">]>\n'
    '<robot name="x"><link name="&secret;"/></robot>\n'
)


def _huge() -> bytes:
    """A valid boom padded with a comment to just over the size cap."""
    padding = "<!-- " + "x" * (MAX_URDF_BYTES + 10) + " -->\n"
    return _sub("<robot", padding + "<robot")


def _deeply_nested(depth: int = 100_000) -> bytes:
    """A boom whose first link holds ``depth`` nested elements (a parser stack bomb)."""
    return _in_link("link1", "<inertial>", "<a>" * depth + "</a>" * depth + "<inertial>")


def _branch() -> bytes:
    """An extra revolute joint on a side branch, not between the base and the tip."""
    return _before_end(
        '  <link name="side"><inertial><mass value="10"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>\n'
        '  <joint name="side_joint" type="revolute"><parent link="link2"/><child link="side"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>\n'
    )


def _only_slew() -> bytes:
    """A boom of one actuated joint: a 3-D tip position cannot be followed."""
    return (
        b'<robot name="stub">\n'
        b'  <link name="base_link"/>\n'
        b'  <link name="arm"><inertial><origin xyz="1 0 0"/><mass value="10"/>'
        b'<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>\n'
        b'  <joint name="slew" type="revolute"><parent link="base_link"/><child link="arm"/>'
        b'<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>\n'
        b'  <link name="tip"/>\n'
        b'  <joint name="tip_joint" type="fixed"><parent link="arm"/><child link="tip"/>'
        b'<origin xyz="2 0 0"/></joint>\n'
        b"</robot>\n"
    )


def _without_tip() -> bytes:
    text = BASE_TEXT.replace('  <link name="tip"/>\n', "")
    return _sub(_joint_block("tip_joint"), "", text)


def _latin1_in_comment() -> bytes:
    return _sub("Frames: z up", "Frames: z up (\xb0)").decode().encode("latin-1")


def _latin1_declared() -> bytes:
    text = BASE_TEXT.replace('<?xml version="1.0"?>', '<?xml version="1.0" encoding="ISO-8859-1"?>')
    return text.replace('name="link6"', 'name="link\xb06"').encode("latin-1")


def _utf16() -> bytes:
    return BASE_TEXT.replace('<?xml version="1.0"?>', "").encode("utf-16")


BAD_URDFS: list[BadUrdf] = [
    # ---- not a URDF at all
    BadUrdf("empty", lambda: b"", BoomFileError, "empty"),
    BadUrdf("whitespace", lambda: b"  \n\t\n", BoomFileError, "empty"),
    BadUrdf("plain text", lambda: b"slew boom1 boom2\n", BoomFileError, "not well-formed XML"),
    BadUrdf("binary", lambda: bytes(range(256)) * 8, BoomFileError, "XML|UTF-8"),
    BadUrdf(
        "truncated",
        lambda: BASE_TEXT[: len(BASE_TEXT) // 2].encode(),
        BoomFileError,
        "not well-formed XML",
    ),
    BadUrdf(
        "truncated inside a tag",
        lambda: BASE_TEXT[: BASE_TEXT.index('<joint name="boom3"') + 12].encode(),
        BoomFileError,
        "not well-formed XML",
    ),
    BadUrdf(
        "mismatched tag",
        lambda: _in_link("link4", "</inertial>", "</inertia>"),
        BoomFileError,
        "mismatched tag",
        marker="</inertia>\n    <visual>",
    ),
    BadUrdf(
        "html",
        lambda: b"<html><body><p>boom</p></body></html>",
        BoomFileError,
        "root element is <html>",
        marker="<html>",
    ),
    BadUrdf(
        "sdf",
        lambda: b'<sdf version="1.7"><model name="boom"/></sdf>',
        BoomFileError,
        "root element is <sdf>",
        marker="<sdf",
    ),
    BadUrdf(
        "robot without joints",
        lambda: b'<robot name="r"><link name="a"/></robot>',
        BoomFileError,
        "no joints",
    ),
    BadUrdf(
        "robot without name",
        lambda: _sub('<robot name="pump_boom_6">', "<robot>"),
        BoomFileError,
        "name",
        marker="<robot>",
    ),
    BadUrdf(
        "only fixed joints",
        lambda: re.sub(r'type="revolute"', 'type="fixed"', BASE_TEXT).encode(),
        BoomModelError,
        "no actuated joint",
    ),
    # ---- tip and slew
    BadUrdf("no tip frame", _without_tip, UnknownFrameError, "no frame 'tip'"),
    BadUrdf(
        "unknown tip name",
        lambda: BASE_TEXT.encode(),
        UnknownFrameError,
        "no frame 'nozzle'",
        load={"tip": "nozzle"},
    ),
    BadUrdf(
        "unknown slew name",
        lambda: BASE_TEXT.encode(),
        UnknownJointError,
        "no slew joint 'turntable'",
        load={"slew": "turntable"},
    ),
    BadUrdf(
        "slew not vertical",
        lambda: _in_joint("slew", '<axis xyz="0 0 1"/>', '<axis xyz="1 0 0"/>'),
        BoomModelError,
        "'slew', given as the slew, turns about \\(1, 0, 0\\).*not the vertical",
    ),
    BadUrdf(
        "a boom joint named as the slew",
        lambda: BASE_TEXT.encode(),
        BoomModelError,
        "'boom3', given as the slew, is carried by joint 'boom2'",
        load={"slew": "boom3"},
    ),
    BadUrdf(
        "only one actuated joint",
        _only_slew,
        BoomModelError,
        "at least 3",
    ),
    # ---- joint types
    BadUrdf(
        "prismatic joint",
        lambda: _in_joint("boom3", 'type="revolute"', 'type="prismatic"'),
        BoomFileError,
        "'boom3' is of type 'prismatic'",
        marker='<joint name="boom3"',
    ),
    BadUrdf(
        "continuous joint",
        lambda: _in_joint("boom6", 'type="revolute"', 'type="continuous"'),
        BoomFileError,
        "'boom6' is of type 'continuous'.*revolute with limits",
        marker='<joint name="boom6"',
    ),
    BadUrdf(
        "floating joint",
        lambda: _in_joint("slew", 'type="revolute"', 'type="floating"'),
        BoomFileError,
        "'slew' is of type 'floating'",
        marker='<joint name="slew"',
    ),
    BadUrdf(
        "planar joint",
        lambda: _in_joint("boom2", 'type="revolute"', 'type="planar"'),
        BoomFileError,
        "'boom2' is of type 'planar'",
        marker='<joint name="boom2"',
    ),
    BadUrdf(
        "unknown joint type",
        lambda: _in_joint("boom2", 'type="revolute"', 'type="hinge"'),
        BoomFileError,
        "'boom2' is of type 'hinge'",
        marker='<joint name="boom2"',
    ),
    BadUrdf(
        "joint without type",
        lambda: _in_joint("boom2", ' type="revolute"', ""),
        BoomFileError,
        "'boom2' has no type",
        marker='<joint name="boom2"',
    ),
    BadUrdf(
        "joint without name",
        lambda: _in_joint("boom2", 'name="boom2" ', ""),
        BoomFileError,
        "joint without a name",
        marker='<joint type="revolute">',
    ),
    BadUrdf(
        "mimic joint",
        lambda: _in_joint("boom6", "<limit", '<mimic joint="boom5" multiplier="1"/><limit'),
        BoomFileError,
        "'boom6'.*mimic",
        marker="<mimic",
    ),
    # ---- limits
    BadUrdf(
        "missing limit",
        lambda: _sub(
            _joint_block("boom2"),
            re.sub(r"\s*<limit[^>]*/>", "", _joint_block("boom2")),
        ),
        BoomFileError,
        "'boom2' has no <limit>",
        marker='<joint name="boom2"',
    ),
    BadUrdf(
        "limit without upper",
        lambda: _in_joint("boom3", ' upper="3.1415926535897931"', ""),
        BoomFileError,
        "'boom3'.*lower and upper",
        marker='<limit lower="0" effort',
    ),
    BadUrdf(
        "inverted limits",
        lambda: _in_joint("boom3", _BOOM3_LIMIT, '<limit lower="2" upper="1"'),
        BoomFileError,
        "'boom3': lower limit 2.0 is not below upper limit 1.0",
        marker='<limit lower="2" upper="1"',
    ),
    BadUrdf(
        "equal limits",
        lambda: _in_joint("boom3", _BOOM3_LIMIT, '<limit lower="1" upper="1"'),
        BoomFileError,
        "'boom3': lower limit 1.0 is not below upper limit 1.0",
        marker='<limit lower="1" upper="1"',
    ),
    BadUrdf(
        "limit not a number",
        lambda: _in_joint("boom3", _BOOM3_LIMIT, '<limit lower="zero" upper="3.14"'),
        BoomFileError,
        "lower='zero'.*not a number",
        marker='lower="zero"',
    ),
    BadUrdf(
        "limit with two numbers",
        lambda: _in_joint("boom3", _BOOM3_LIMIT, '<limit lower="0 1" upper="3.14"'),
        BoomFileError,
        "lower='0 1'.*one number",
        marker='lower="0 1"',
    ),
    BadUrdf(
        "infinite limit",
        lambda: _in_joint("boom3", _BOOM3_LIMIT, '<limit lower="0" upper="inf"'),
        BoomFileError,
        "upper='inf'.*finite",
        marker='upper="inf"',
    ),
    BadUrdf(
        "overflowing limit",
        lambda: _in_joint("boom3", _BOOM3_LIMIT, '<limit lower="0" upper="1e999"'),
        BoomFileError,
        "upper='1e999'.*finite",
        marker='upper="1e999"',
    ),
    # ---- masses and inertias
    BadUrdf(
        "zero mass",
        lambda: _in_link("link3", _LINK3_MASS, '<mass value="0"/>'),
        BoomFileError,
        "'link3': mass 0.0 kg must be positive",
        marker='<mass value="0"/>',
    ),
    BadUrdf(
        "negative mass",
        lambda: _in_link("link3", _LINK3_MASS, '<mass value="-2354"/>'),
        BoomFileError,
        "'link3': mass -2354.0 kg must be positive",
        marker='<mass value="-2354"/>',
    ),
    BadUrdf(
        "NaN mass",
        lambda: _in_link("link3", _LINK3_MASS, '<mass value="nan"/>'),
        BoomFileError,
        "value='nan'.*finite",
        marker='<mass value="nan"/>',
    ),
    BadUrdf(
        "mass without value",
        lambda: _in_link("link3", _LINK3_MASS, "<mass/>"),
        BoomFileError,
        "'link3'.*<mass> has no value",
        marker="<mass/>",
    ),
    BadUrdf(
        "mass with two numbers",
        lambda: _in_link("link3", _LINK3_MASS, '<mass value="2354 1"/>'),
        BoomFileError,
        "value='2354 1'.*one number",
        marker='<mass value="2354 1"/>',
    ),
    BadUrdf(
        "link without inertial carried by a joint",
        lambda: _sub(_link_block("link4"), '  <link name="link4"/>\n'),
        BoomModelError,
        "'boom4' carries no mass",
    ),
    BadUrdf(
        "zero inertia",
        lambda: _in_link(
            "link3", _LINK3_INERTIA, 'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"'
        ),
        BoomFileError,
        "'link3': inertia .*positive definite",
        marker='ixx="0" ixy="0"',
    ),
    BadUrdf(
        "negative inertia",
        lambda: _in_link("link3", 'ixx="2.354"', 'ixx="-2.354"'),
        BoomFileError,
        "'link3': inertia .*positive definite",
        marker='ixx="-2.354"',
    ),
    BadUrdf(
        "inertia not positive definite",
        lambda: _in_link("link3", 'ixy="0"', 'ixy="30000"'),
        BoomFileError,
        "'link3': inertia .*positive definite",
        marker='ixy="30000"',
    ),
    BadUrdf(
        "inertia breaking the triangle inequality",
        lambda: _in_link("link3", 'izz="22459.1216667"', 'izz="90000"'),
        BoomFileError,
        "'link3': inertia .*triangle inequality",
        marker='izz="90000"',
    ),
    BadUrdf(
        "NaN inertia",
        lambda: _in_link("link3", 'iyy="22459.1216667"', 'iyy="NaN"'),
        BoomFileError,
        "iyy='NaN'.*finite",
        marker='iyy="NaN"',
    ),
    # ---- geometry
    BadUrdf(
        "NaN in an origin",
        lambda: _in_joint("boom4", 'xyz="10.7 0 0"', 'xyz="10.7 nan 0"'),
        BoomFileError,
        "xyz='10.7 nan 0'.*finite",
        marker='xyz="10.7 nan 0"',
    ),
    BadUrdf(
        "infinite rpy",
        lambda: _in_joint("boom4", 'rpy="0 3.1415926535897931 0"', 'rpy="0 -inf 0"'),
        BoomFileError,
        "rpy='0 -inf 0'.*finite",
        marker='rpy="0 -inf 0"',
    ),
    BadUrdf(
        "origin with two numbers",
        lambda: _in_joint("boom4", 'xyz="10.7 0 0"', 'xyz="10.7 0"'),
        BoomFileError,
        "xyz='10.7 0'.*3 numbers",
        marker='xyz="10.7 0"',
    ),
    BadUrdf(
        "origin with four numbers",
        lambda: _in_joint("boom4", 'xyz="10.7 0 0"', 'xyz="10.7 0 0 1"'),
        BoomFileError,
        "xyz='10.7 0 0 1'.*3 numbers",
        marker='xyz="10.7 0 0 1"',
    ),
    BadUrdf(
        "zero axis",
        lambda: _in_joint("boom4", '<axis xyz="0 -1 0"/>', '<axis xyz="0 0 0"/>'),
        BoomFileError,
        "'boom4'.*axis.*zero",
        marker='<axis xyz="0 0 0"/>',
    ),
    BadUrdf(
        "astronomical length",
        lambda: _in_joint("boom4", 'xyz="10.7 0 0"', 'xyz="1e200 0 0"'),
        BoomFileError,
        "xyz='1e200 0 0'.*beyond",
        marker='xyz="1e200 0 0"',
    ),
    BadUrdf(
        "astronomical mass",
        lambda: _in_link("link3", _LINK3_MASS, '<mass value="1e300"/>'),
        BoomFileError,
        "value='1e300'.*beyond",
        marker='<mass value="1e300"/>',
    ),
    # ---- structure
    BadUrdf(
        "unknown parent link",
        lambda: _in_joint("boom3", '<parent link="link2"/>', '<parent link="link9"/>'),
        BoomFileError,
        "'boom3'.*parent link 'link9'",
        marker='<parent link="link9"/>',
    ),
    BadUrdf(
        "unknown child link",
        lambda: _in_joint("boom3", '<child link="link3"/>', '<child link="link33"/>'),
        BoomFileError,
        "'boom3'.*child link 'link33'",
        marker='<child link="link33"/>',
    ),
    BadUrdf(
        "joint without parent",
        lambda: _in_joint("boom3", '<parent link="link2"/>', ""),
        BoomFileError,
        "'boom3'.*<parent",
        marker='<joint name="boom3"',
    ),
    BadUrdf(
        "link with two parents (a loop)",
        lambda: _in_joint("boom3", '<child link="link3"/>', '<child link="link1"/>'),
        BoomFileError,
        "'link1'.*(two|second) parent",
        marker='<child link="link1"/>\n    <origin xyz="10.8',
    ),
    BadUrdf(
        "two root links",
        lambda: _before_end('  <link name="orphan"/>\n'),
        BoomFileError,
        "root",
    ),
    BadUrdf(
        "duplicate joint name",
        lambda: _in_joint("boom4", 'name="boom4"', 'name="boom3"'),
        BoomFileError,
        "duplicate joint name 'boom3'",
        marker='<joint name="boom3" type="revolute">\n    <parent link="link3"/>',
    ),
    BadUrdf(
        "duplicate link name",
        lambda: _sub('<link name="tip"/>', '<link name="tip"/>\n  <link name="tip"/>'),
        BoomFileError,
        "duplicate link name 'tip'",
        marker='<link name="tip"/>\n  <joint',
    ),
    BadUrdf(
        "a joint and a link both named tip",
        lambda: _sub('<joint name="tip_joint"', '<joint name="tip"'),
        BoomModelError,
        "2 frames .* are named 'tip'",
    ),
    BadUrdf(
        "a revolute joint off the tip's chain",
        _branch,
        BoomModelError,
        "'side_joint'.*not between",
    ),
    # ---- encodings
    BadUrdf(
        "latin-1 byte undeclared",
        _latin1_in_comment,
        BoomFileError,
        "not UTF-8 text \\(byte 0xb0",
        marker="Frames: z up",
    ),
    BadUrdf(
        "latin-1 declared",
        _latin1_declared,
        BoomFileError,
        "not UTF-8 text \\(byte 0xb0",
        marker='name="link\ufffd6"',
    ),
    BadUrdf("UTF-16", _utf16, BoomFileError, "not UTF-8 text \\(byte 0xff", marker=""),
    # ---- attacks and sizes
    BadUrdf("billion laughs", lambda: _BILLION_LAUGHS.encode(), BoomFileError, "DOCTYPE"),
    BadUrdf("external entity", lambda: _EXTERNAL_ENTITY.encode(), BoomFileError, "DOCTYPE"),
    BadUrdf("huge file", _huge, BoomFileError, "larger than the 8 MiB limit"),
    BadUrdf("deeply nested elements", _deeply_nested, BoomFileError, "nested deeper"),
]
