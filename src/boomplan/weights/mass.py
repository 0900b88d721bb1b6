"""The mass-matrix weights of the minimum kinetic energy step (MinKE, not the paper's).

W = M(θ), the joint-space mass matrix (CRBA, :meth:`BoomModel.mass_matrix`): the
minimiser of ½ΔθᵀMΔθ subject to JΔθ = e is the minimum kinetic energy step
M⁻¹Jᵀ(JM⁻¹Jᵀ)⁻¹e.
"""

from __future__ import annotations

import numpy as np

from boomplan.model.boom import BoomModel

__all__ = ["scaled_mass_matrix"]


def scaled_mass_matrix(boom: BoomModel, q: np.ndarray) -> np.ndarray:
    """M(θ) / max_i M_ii: the same minimiser, numbers near 1 (symmetrised against rounding)."""
    M = boom.mass_matrix(q)
    M = 0.5 * (M + M.T)
    return M / float(np.max(np.diag(M)))
