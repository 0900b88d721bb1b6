"""Write docs/obstacles.png (README): WNI's +X move beside a building, under a power line.

python docs/make_obstacles_figure.py
"""

from pathlib import Path

import boomplan
from boomplan.obstacles.figure import write_postures_figure

boom = boomplan.paper_boom()
q0 = boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
path = boomplan.line(boom.tip_position(q0), delta=[10.0, 0, 0], step=0.1)
site = [
    boomplan.Box([40, -15, 0], [60, 15, 30], name="building"),
    boomplan.Capsule([21, -40, 20.5], [21, 40, 20.5], 0.05, name="power line"),
]
free = boomplan.plan(boom, q0, path, method="wni")
kept = boomplan.plan(boom, q0, path, method="wni", obstacles=site, clearance=0.5)
out = Path(__file__).resolve().parent / "obstacles.png"
write_postures_figure(out, [("WNI, no obstacles", free), ("WNI, clearance 0.5 m", kept)], site)
print(out, kept.status, kept.message)
