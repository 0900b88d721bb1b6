"""Planner methods: the paper's NI, WNI and AWNI, and the WLN, SNS and MinKE baselines.

* :mod:`~boomplan.methods.registry`: methods by name, the formulations each takes.
* :mod:`~boomplan.methods.paper`: NI / WNI / AWNI (working sets, directions, switching).
* :mod:`~boomplan.methods.baselines`: WLN, SNS, MinKE (not in Liu et al. 2023).
"""

from boomplan.methods.paper import METHODS, MethodSettings, WorkingSetPolicy, method_settings
from boomplan.methods.registry import (
    BASELINE_METHODS,
    METHOD_SPECS,
    MethodSpec,
    Policy,
    check_step_solver,
    make_policy,
    method_spec,
)

__all__ = [
    "BASELINE_METHODS",
    "METHODS",
    "METHOD_SPECS",
    "MethodSettings",
    "MethodSpec",
    "Policy",
    "WorkingSetPolicy",
    "check_step_solver",
    "make_policy",
    "method_settings",
    "method_spec",
]
