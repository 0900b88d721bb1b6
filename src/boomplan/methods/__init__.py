"""Planner methods: the paper's NI, WNI and AWNI, and the WLN, SNS and MinKE baselines.

* :mod:`~boomplan.methods.registry`: methods by name (one line each), their formulations.
* :mod:`~boomplan.methods.paper`: NI / WNI / AWNI (working sets, directions, switching).
* :mod:`~boomplan.methods.baselines`: WLN, SNS, MinKE (not in Liu et al. 2023).
"""

from boomplan.methods.alternative import Alternative
from boomplan.methods.paper import METHODS, MethodSettings, WorkingSetPolicy, method_settings
from boomplan.methods.registry import (
    BASELINE_METHODS,
    METHOD_SPECS,
    MethodEntry,
    Policy,
    check_step_solver,
    make_policy,
    method_spec,
    register_method,
)

__all__ = [
    "BASELINE_METHODS",
    "METHODS",
    "METHOD_SPECS",
    "Alternative",
    "MethodEntry",
    "MethodSettings",
    "Policy",
    "WorkingSetPolicy",
    "check_step_solver",
    "make_policy",
    "method_settings",
    "method_spec",
    "register_method",
]
