"""Mutated URDFs, loaded in a guarded child process.

:func:`mutate` turns a valid boom file into a randomly damaged one (lines
deleted, duplicated or swapped, numbers and names replaced by hostile values,
tags renamed, bytes inserted, the text truncated, entity declarations or deep
nesting added). :class:`LoadWorker` loads files with ``boomplan.load_boom`` in
a child interpreter under an address-space cap, one JSON answer per file, and
sees a crash (the child dies), a hang (no answer within the time limit) or an
exception that is not a ``BoomplanError`` (a bug) for what it is, then starts
a fresh child and carries on. Used by ``test_urdf_fuzz.py`` (a short run in CI)
and ``benchmarks/fuzz_urdf.py`` (long runs).
"""

from __future__ import annotations

import json
import os
import random
import re
import resource
import selectors
import subprocess
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from boomplan.model.boom import bundled_urdf

__all__ = ["BASES", "LoadOutcome", "LoadWorker", "mutate"]

#: The documents mutations start from.
BASES = {name: bundled_urdf(name).read_text() for name in ("pump_boom_6", "pump_boom_5")}

#: Values a mutated number or attribute may take.
HOSTILE_VALUES = [
    "nan", "NaN", "inf", "-inf", "1e999", "-1e999", "1e300", "-1e300", "1e-320", "0", "-0",
    "-1", "1e9", "1e10", "", " ", "abc", "1 2", "1,5", "0x10", "+", "--1", "1e", "١",
    "3.14 3.14 3.14", "0 0 0", "1 0", "1 0 0 0",
]  # fmt: skip

#: Names and keywords a mutated attribute may take.
HOSTILE_NAMES = [
    "revolute", "continuous", "prismatic", "fixed", "floating", "planar", "hinge",
    "base_link", "turret", "link1", "link3", "link6", "tip", "slew", "boom2", "boom6", "world",
    "", "&amp;", "x" * 300,
]  # fmt: skip

HOSTILE_SNIPPETS = [
    "<", ">", "&", '"', "'", "\x00", "\xff", "<!--", "-->", "<![CDATA[", "]]>", "&lol;",
    "<?xml version='1.0'?>", "<!DOCTYPE r [<!ENTITY a 'aaaa'>]>", "</robot>", "<robot>",
    '<link name="extra"/>', '<joint name="j" type="revolute"/>', '<mimic joint="boom5"/>',
    "<a>" * 600 + "</a>" * 600, "\ufeff", "\u202e",
]  # fmt: skip

HOSTILE_TAGS = ["joint", "link", "robot", "limit", "inertial", "mass", "axis", "origin", "mimic",
                "parent", "child", "transmission", "gazebo", "x"]  # fmt: skip

_NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")
_ATTRIBUTE = re.compile(r'(\w+)="([^"]*)"')
_TAG = re.compile(r"<(/?)(\w+)")
_BLOCK = re.compile(r"  <(link|joint) [^>]*?(?:/>|>.*?</\1>)\n", re.S)


def _replace_match(text: str, pattern: re.Pattern, rng: random.Random, make) -> str:
    matches = list(pattern.finditer(text))
    if not matches:
        return text
    m = rng.choice(matches)
    return text[: m.start()] + make(m) + text[m.end() :]


def _mutate_once(text: str, rng: random.Random) -> str:
    lines = text.split("\n")
    kind = rng.randrange(14)
    if kind == 0 and len(lines) > 1:  # delete a line
        del lines[rng.randrange(len(lines))]
    elif kind == 1:  # duplicate a line
        i = rng.randrange(len(lines))
        lines.insert(i, lines[i])
    elif kind == 2:  # swap two lines
        i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
        lines[i], lines[j] = lines[j], lines[i]
    elif kind == 3:  # a number becomes a hostile value
        return _replace_match(text, _NUMBER, rng, lambda m: rng.choice(HOSTILE_VALUES))
    elif kind == 4:  # an attribute value becomes a hostile value or name
        pool = HOSTILE_VALUES + HOSTILE_NAMES
        return _replace_match(text, _ATTRIBUTE, rng, lambda m: f'{m.group(1)}="{rng.choice(pool)}"')
    elif kind == 5:  # an attribute disappears
        return _replace_match(text, _ATTRIBUTE, rng, lambda m: "")
    elif kind == 6:  # truncated
        return text[: rng.randrange(len(text))]
    elif kind == 7:  # hostile characters inserted
        i = rng.randrange(len(text))
        return text[:i] + rng.choice(HOSTILE_SNIPPETS) + text[i:]
    elif kind == 8:  # a tag renamed (opening or closing)
        return _replace_match(text, _TAG, rng, lambda m: f"<{m.group(1)}{rng.choice(HOSTILE_TAGS)}")
    elif kind == 9:  # a link or joint deleted
        return _replace_match(text, _BLOCK, rng, lambda m: "")
    elif kind == 10:  # a link or joint duplicated
        return _replace_match(text, _BLOCK, rng, lambda m: m.group(0) * 2)
    elif kind == 11:  # a line from the other boom
        other = rng.choice(list(BASES.values())).split("\n")
        lines[rng.randrange(len(lines))] = rng.choice(other)
    elif kind == 12:  # one character changed
        i = rng.randrange(len(text))
        return (
            text[:i] + chr(rng.choice([0, 9, 10, 32, 34, 38, 60, 62, 0xB0, 0xFFFD])) + text[i + 1 :]
        )
    else:  # an attribute name changed
        names = ["name", "type", "link", "xyz", "rpy", "value", "lower", "upper", "joint", "ixx"]
        return _replace_match(
            text, _ATTRIBUTE, rng, lambda m: f'{rng.choice(names)}="{m.group(2)}"'
        )
    return "\n".join(lines)


def mutate(rng: random.Random) -> bytes:
    """A randomly damaged copy of a bundled boom file (1 to 3 mutations)."""
    text = BASES[rng.choice(sorted(BASES))]
    for _ in range(rng.choice([1, 1, 1, 2, 3])):
        text = _mutate_once(text, rng)
    if rng.random() < 0.05:  # sometimes not UTF-8 at all
        return text.encode("latin-1", errors="replace")
    return text.encode("utf-8", errors="surrogatepass")


@dataclass(frozen=True)
class LoadOutcome:
    """How one load ended.

    Attributes:
        kind: "loaded", "error" (a BoomplanError), "bug" (another exception, or
            a loaded model with non-finite kinematics), "crash" or "hang".
        detail: Error class and message, or what went wrong.
        seconds: Wall time of the load as seen by the parent.
    """

    kind: str
    detail: str
    seconds: float

    @property
    def clean(self) -> bool:
        """A loaded, sane model or a library error: what every bad file must give."""
        return self.kind in ("loaded", "error")


_WORKER = r"""
import importlib, json, sys, traceback
import numpy as np
import boomplan

module, _, function = sys.argv[1].partition(":")
loader = getattr(importlib.import_module(module), function)

def sane(boom):
    rng = np.random.default_rng(0)
    values = [boom.axis_inertias]
    for _ in range(5):
        q = rng.uniform(boom.lower, boom.upper)
        tip, jacobian = boom.tip_kinematics(q)
        values += [tip, jacobian, boom.mass_matrix(q), boom.gravity_torques(q)]
    return all(np.all(np.isfinite(v)) for v in values)

print(json.dumps({"ready": True}), flush=True)
for request in sys.stdin:
    path, kwargs = json.loads(request)
    try:
        boom = loader(path, **kwargs)
        answer = {"kind": "loaded", "detail": f"{boom.nq} joints"}
        if isinstance(boom, boomplan.BoomModel) and not sane(boom):
            answer = {"kind": "bug", "detail": "loaded with non-finite kinematics or dynamics"}
    except boomplan.BoomplanError as error:
        answer = {"kind": "error", "detail": f"{type(error).__name__}: {error}"}
    except BaseException as error:
        last = traceback.format_exc().strip().splitlines()[-3:]
        answer = {"kind": "bug", "detail": f"{type(error).__name__}: {error} | {' / '.join(last)}"}
    print(json.dumps(answer), flush=True)
"""


class LoadWorker:
    """Loads URDF files in a child interpreter, surviving its crashes and hangs.

    Args:
        timeout: Seconds one load may take before it counts as a hang.
        memory_mib: Address-space cap of the child, MiB (a blow-up then shows
            as a MemoryError, i.e. a bug, or a crash).
        loader: ``"module:function"`` that loads a path (default
            ``boomplan:load_boom``; the harness's own test passes others).
        python_path: Extra folder on the child's import path.
    """

    def __init__(
        self,
        timeout: float = 20.0,
        memory_mib: int = 1536,
        loader: str = "boomplan:load_boom",
        python_path: Path | None = None,
    ) -> None:
        self.timeout = timeout
        self.memory_mib = memory_mib
        self.loader = loader
        self.python_path = python_path
        self._child: subprocess.Popen | None = None
        self._selector: selectors.DefaultSelector | None = None

    def __enter__(self) -> LoadWorker:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self._child is not None:
            if self._child.poll() is None:
                self._child.kill()
            self._child.wait()
            for stream in (self._child.stdin, self._child.stdout):
                if stream is not None:
                    stream.close()
            self._child = None

    def _limit(self) -> None:
        limit = self.memory_mib * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    def _start(self) -> None:
        env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
        if self.python_path is not None:
            env["PYTHONPATH"] = os.pathsep.join([str(self.python_path), env.get("PYTHONPATH", "")])
        self._child = subprocess.Popen(
            [sys.executable, "-c", _WORKER, self.loader],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,  # urdfdom writes its complaints here
            text=True,
            preexec_fn=self._limit,
            env=env,
        )
        self._selector = selectors.DefaultSelector()
        self._selector.register(self._child.stdout, selectors.EVENT_READ)
        ready = self._read_line(timeout=120.0)
        if not ready or "ready" not in ready:
            raise RuntimeError("the load worker did not start")

    def _read_line(self, timeout: float) -> str | None:
        """The child's next line; "" if it died (end of file), None if it is silent."""
        assert self._child is not None and self._selector is not None
        if not self._selector.select(timeout):
            return None
        return self._child.stdout.readline()

    def load(self, path: str | Path, **kwargs: object) -> LoadOutcome:
        """Load one file; a crash or a hang is an outcome, not an exception."""
        if self._child is None or self._child.poll() is not None:
            self.close()
            self._start()
        assert self._child is not None
        started = time.perf_counter()
        try:
            self._child.stdin.write(json.dumps([str(path), kwargs]) + "\n")
            self._child.stdin.flush()
        except BrokenPipeError:
            pass
        line = self._read_line(self.timeout)
        elapsed = time.perf_counter() - started
        if line is None:
            self.close()
            return LoadOutcome("hang", f"no answer within {self.timeout:g} s", elapsed)
        if not line:
            code = self._child.wait()
            self.close()
            return LoadOutcome("crash", f"the child died with exit code {code}", elapsed)
        answer = json.loads(line)
        return LoadOutcome(answer["kind"], answer["detail"], elapsed)

    def load_all(
        self, documents: Iterable[bytes], folder: Path, kwargs: Sequence[dict] | None = None
    ) -> list[LoadOutcome]:
        """Write each document to ``folder`` and load it; one outcome per document."""
        outcomes = []
        for i, data in enumerate(documents):
            path = folder / f"case{i:05d}.urdf"
            path.write_bytes(data)
            outcomes.append(self.load(path, **(kwargs[i] if kwargs else {})))
            path.unlink()
        return outcomes
