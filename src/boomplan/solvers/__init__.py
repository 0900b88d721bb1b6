"""Step solvers: the paper's closed form, SNS, and QPs through qpsolvers or persistent backends.

* :mod:`~boomplan.solvers.registry`: :func:`make_step_solver`, one line per backend.
* :mod:`~boomplan.solvers.closed_form`: eqs. (8)–(15) and the weighted least-norm form.
* :mod:`~boomplan.solvers.qp`: any qpsolvers backend, one problem at a time.
* :mod:`~boomplan.solvers.persistent`: DAQP, ProxQP and OSQP kept alive and warm-started.
* :mod:`~boomplan.solvers.sns`: the SNS step (saturation in the null space, task scaling).
"""

from boomplan.solvers.registry import (
    CLOSED_FORM_VARIANTS,
    DEFAULT_QP_BACKEND,
    FORMULATIONS,
    SOLVERS,
    as_step_solver,
    make_step_solver,
    register_solver,
)

__all__ = [
    "CLOSED_FORM_VARIANTS",
    "DEFAULT_QP_BACKEND",
    "FORMULATIONS",
    "SOLVERS",
    "as_step_solver",
    "make_step_solver",
    "register_solver",
]
