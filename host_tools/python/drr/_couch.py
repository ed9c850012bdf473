# SPDX-License-Identifier: Apache-2.0
"""drr.couch_correction: the couch motion that undoes a registered setup error, as drr-register
prints it (host_tools/common/couch_correction.hpp states the IEC 61217 conventions and what a
physicist must confirm for the machine)."""
from dataclasses import dataclass

from . import _drr
from ._types import Pose


@dataclass(frozen=True)
class CouchCorrection:
    """Translations in mm along the IEC TABLE TOP axes as the couch stood when imaged (lateral +X,
    longitudinal +Y toward the gantry, vertical +Z up), angles in degrees with IEC signs, in the
    order the couch makes them. A 4-DoF couch makes no pitch or roll: what it leaves are the residuals."""

    dof: int  # 4 or 6
    patient_support_deg: float
    lateral_mm: float
    longitudinal_mm: float
    vertical_mm: float
    rotation_deg: float
    pitch_deg: float
    roll_deg: float
    residual_pitch_deg: float
    residual_roll_deg: float
    summary: str  # "couch: lat +2.10 mm, long -1.30, vert +0.40, rotation +1.20 deg, ..."


def couch_correction(
    found, start=Pose(), dof: str = "6dof", patient_support_deg: float = 0.0, residual_from=None
) -> CouchCorrection:
    """The couch motion that moves the patient found at pose `found` (RegisterResult.pose) back to
    `start` (where the search began: the plan), for a couch of dof "6dof" or "4dof".
    patient_support_deg: the couch angle when the radiographs were taken.
    residual_from (4dof): the pose of a search of all six parameters, whose pitch and roll are what
    the couch leaves. Without it the residuals are `found`'s own, which are zero when `found` came
    from a 4-DoF search (rx and ry held): Context.register_couch runs both searches, as
    drr-register --couch 4dof does. ValueError for a pose that is not finite or an unknown dof."""
    return CouchCorrection(**_drr._couch_correction(found, start, dof, patient_support_deg, residual_from))
