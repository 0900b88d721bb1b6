"""What the reliability measures of issue 13 cost (prints medians; not a test).

* per-thread Pinocchio workspaces: ``BoomModel.tip_kinematics`` (thread-local
  ``Data`` and the argument check) against the bare Pinocchio calls on one Data;
* URDF loading: the in-process parse of a valid boom against the child process
  that re-parses a refused document for urdfdom's detail (error path only);
* atomic writes: ``atomic_write_text`` (temp file, fsync, rename) against
  ``Path.write_text`` for a plan's CSV-sized text.

Run: ``python benchmarks/reliability_costs.py``.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import pinocchio as pin

import boomplan
from boomplan.io import atomic_write_text
from boomplan.model import urdf_check


def _median_time(call: Callable[[], object], repeats: int, number: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(number):
            call()
        times.append((time.perf_counter() - start) / number)
    return statistics.median(times)


def main() -> None:
    boom = boomplan.paper_boom()
    q = boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
    model, data, tip = boom.pinocchio_model, boom.pinocchio_model.createData(), boom._tip_id

    def bare() -> None:
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacement(model, data, tip).translation.copy()
        pin.getFrameJacobian(model, data, tip, pin.LOCAL_WORLD_ALIGNED)[:3].copy()

    t_bare = _median_time(bare, 7, 20000)
    t_boom = _median_time(lambda: boom.tip_kinematics(q), 7, 20000)
    print(
        f"tip kinematics: bare Pinocchio {1e6 * t_bare:.2f} us, BoomModel {1e6 * t_boom:.2f} us "
        f"(ratio {t_boom / t_bare:.2f})"
    )

    text = boomplan.bundled_urdf("pump_boom_6").read_text()
    t_parse = _median_time(lambda: pin.buildModelFromXML(text), 5, 50)
    t_child = _median_time(lambda: urdf_check._parser_detail(text), 3, 1)
    print(
        f"URDF parse in process {1e3 * t_parse:.2f} ms; child re-parse for the detail "
        f"{1e3 * t_child:.0f} ms (ratio {t_child / t_parse:.0f}, error path only)"
    )

    payload = "x" * 15000
    with tempfile.TemporaryDirectory() as folder:
        target = Path(folder) / "q.csv"
        t_plain = _median_time(lambda: target.write_text(payload), 5, 50)
        t_atomic = _median_time(lambda: atomic_write_text(target, payload), 5, 50)
    print(
        f"15 kB file: write_text {1e3 * t_plain:.3f} ms, atomic (fsync) {1e3 * t_atomic:.3f} ms "
        f"(ratio {t_atomic / t_plain:.1f})"
    )


if __name__ == "__main__":
    main()
