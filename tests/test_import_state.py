"""``import boomplan`` leaves the process's state alone: os.environ and warnings.filters.

qpsolvers imports every QP backend it finds when it is imported; ProxSuite's sets
``KMP_DUPLICATE_LIB_OK`` in ``os.environ`` then, and SciPy's sparse and optimize
modules add warnings filters. boomplan imports them on first use of a backend (or of
a linear program) that needs them, so that importing it changes nothing. Each test
runs in a fresh interpreter: the test process has long imported all of them.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

#: What boomplan's own modules need at import anyway: imported first, so that their
#: filters (NumPy adds its own at import) are not blamed on boomplan.
_CORE = "import numpy, scipy.linalg, pinocchio"

_SNAPSHOT = """
import json, os, sys, warnings
{core}
environ, filters = dict(os.environ), list(warnings.filters)
{body}
print(json.dumps({{
    "environ": sorted(k for k in set(environ) | set(os.environ)
                      if environ.get(k) != os.environ.get(k)),
    "filters": [repr(f) for f in warnings.filters if f not in filters],
    "modules": sorted(m for m in ("qpsolvers", "proxsuite", "osqp", "scipy.sparse",
                                  "scipy.optimize") if m in sys.modules),
}}))
"""


#: Set by ProxSuite at import: this process (the test session) may have it already,
#: which would hide it being set again in the child.
_SET_BY_PROXSUITE = "KMP_DUPLICATE_LIB_OK"


def _changes(body: str) -> dict:
    code = _SNAPSHOT.format(core=_CORE, body=body)
    env = {k: v for k, v in os.environ.items() if k != _SET_BY_PROXSUITE}
    run = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        env={**env, "PYTHONPATH": os.pathsep.join(sys.path)},
        check=True,
    )
    return json.loads(run.stdout.splitlines()[-1])


def test_import_boomplan_changes_no_environment_variable_or_warnings_filter():
    # Every public name, the commands, the paper.
    changes = _changes(
        "import boomplan, boomplan.cli.commands, boomplan.paper.experiments\n"
        "for name in boomplan.__all__: getattr(boomplan, name)"
    )
    assert changes == {"environ": [], "filters": [], "modules": []}


def test_a_backend_through_qpsolvers_imports_it_on_first_use():
    # The default plan (DAQP called natively) needs none of them; a qpsolvers backend
    # (here ProxQP) imports qpsolvers, and ProxSuite sets its variable then, as it would
    # in any program that uses it.
    body = """
import boomplan
boom = boomplan.paper_boom()
q0 = boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
path = boomplan.line(boom.tip_position(q0), [0.3, 0, 0])
assert boomplan.plan(boom, q0, path, "awni").ok
assert "qpsolvers" not in sys.modules
assert boomplan.plan(boom, q0, path, "awni", solver="proxqp").ok
"""
    changes = _changes(body)
    assert "qpsolvers" in changes["modules"] and "proxsuite" in changes["modules"]
    assert changes["environ"] == [_SET_BY_PROXSUITE]
