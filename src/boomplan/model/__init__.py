"""The boom: a URDF on Pinocchio, checked before and after parsing.

* :mod:`~boomplan.model.boom`: :class:`BoomModel` (FK, Jacobian, CRBA, RNEA) and loaders.
* :mod:`~boomplan.model.urdf_check`: URDF validation around Pinocchio's parser.
* :mod:`~boomplan.model.locking`: ``locked_joints`` (Pinocchio's ``buildReducedModel``).
* :mod:`~boomplan.model.urdf_builder`: writes boom URDFs (bundled and generated booms).
"""

from boomplan.model.boom import (
    BoomModel,
    bundled_urdf,
    load_boom,
    load_boom_xml,
    paper_boom,
    second_boom,
)

__all__ = ["BoomModel", "bundled_urdf", "load_boom", "load_boom_xml", "paper_boom", "second_boom"]
