"""Cost of obstacle clearance per sub-trajectory: 0, 1, 10 and 50 obstacles.

    python benchmarks/obstacles.py [--repeats 7] [--method wni]

The paper's pose, the tip 10 m along +X (case 3's move), planned as a QP
(daqp-native). Obstacles: a building in front of section 5 (1), plus a power line
above the boom and boxes and capsules scattered around the site, some of them
within the activation band of the boom (10, 50); every plan must complete.
Prints the median planning time per sub-trajectory and its ratio to the
obstacle-free plan (target: ≤ 1.5× with 10 obstacles).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import boomplan


def site(count: int) -> list[boomplan.Obstacle]:
    """``count`` obstacles: the building first, then a power line, then scattered ones."""
    rng = np.random.default_rng(12)
    obstacles: list[boomplan.Obstacle] = [boomplan.Box([40, -15, 0], [60, 15, 30], name="building")]
    if count > 1:
        obstacles.append(boomplan.Capsule([21, -40, 20.5], [21, 40, 20.5], 0.05, name="line"))
    while len(obstacles) < count:
        side = rng.choice([-1.0, 1.0])
        y = side * rng.uniform(1.5, 30.0)  # beside the boom's plane (y = 0)
        x, z = rng.uniform(-10, 50), rng.uniform(0, 20)
        if len(obstacles) % 2:
            size = rng.uniform(1, 6, 3)
            lower = np.array([x, y if side > 0 else y - size[1], z])
            obstacles.append(boomplan.Box(lower, lower + size))
        else:
            obstacles.append(boomplan.Capsule([x, y, z], [x + 10, y, z], 0.1))
    return obstacles[:count]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--method", default="wni")
    args = parser.parse_args()
    boom = boomplan.paper_boom()
    q0 = boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
    path = boomplan.line(boom.tip_position(q0), delta=[10.0, 0, 0], step=0.1)
    print(
        f"{args.method.upper()}, QP (daqp-native), {path.n_steps} sub-trajectories, "
        f"median of {args.repeats} (runs interleaved; CPU time is the process's, steadier "
        "than wall time on a shared machine)"
    )
    counts = (0, 1, 10, 50)
    wall: dict[int, list[float]] = {c: [] for c in counts}
    cpu: dict[int, list[float]] = {c: [] for c in counts}
    results = {}
    for _ in range(args.repeats):
        for count in counts:
            obstacles = site(count) or None
            start, start_cpu = time.perf_counter(), time.process_time()
            results[count] = boomplan.plan(boom, q0, path, method=args.method, obstacles=obstacles)
            wall[count].append(time.perf_counter() - start)
            cpu[count].append(time.process_time() - start_cpu)
    print("obstacles  status     wall ms/sub-traj  ratio  CPU ms/sub-traj  ratio  iterations")
    base_wall = statistics.median(wall[0]) / path.n_steps * 1e3
    base_cpu = statistics.median(cpu[0]) / path.n_steps * 1e3
    for count in counts:
        per_wall = statistics.median(wall[count]) / path.n_steps * 1e3
        per_cpu = statistics.median(cpu[count]) / path.n_steps * 1e3
        result = results[count]
        iterations = sum(s.iterations for s in result.steps)
        print(
            f"{count:9d}  {result.status!s:9s}  {per_wall:16.3f}  {per_wall / base_wall:5.2f}"
            f"  {per_cpu:15.3f}  {per_cpu / base_cpu:5.2f}  {iterations:10d}"
        )


if __name__ == "__main__":
    main()
