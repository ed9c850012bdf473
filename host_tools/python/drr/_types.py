# SPDX-License-Identifier: Apache-2.0
"""The values the binding (drr._drr) takes and makes, in pure Python: it imports this module itself."""
from typing import NamedTuple, Tuple


class DrrError(Exception):
    """A drr.h call returned a status other than DRR_OK; the call changed nothing.

    status: the negative code (drr.ERR_RANGE, ...); name: its name ("DRR_ERR_RANGE");
    call: the C function that returned it ("drr_render").
    """

    def __init__(self, status: int, name: str, call: str, message: str = ""):
        super().__init__(status, name, call, message)
        self.status = status
        self.name = name
        self.call = call
        self.message = message or name

    def __str__(self) -> str:
        return f"{self.call}: {self.message} ({self.status})"


class Pose(NamedTuple):
    """A rigid pose of the CT in the room (drr_pose): x_room = R (x_ct - isocentre) + t, with
    R = Rz Ry Rx about the fixed room axes. Any sequence of six numbers in this order will do."""

    rx_deg: float = 0.0
    ry_deg: float = 0.0
    rz_deg: float = 0.0
    tx_mm: float = 0.0
    ty_mm: float = 0.0
    tz_mm: float = 0.0


class SearchSpace(NamedTuple):
    """The poses lo[k] <= pose[k] <= hi[k] (drr_search_space), k in Pose's order."""

    lo: Tuple[float, ...]
    hi: Tuple[float, ...]


def symmetric_search(rotation_deg: float, translation_mm: float) -> SearchSpace:
    """Poses within +-rotation_deg about each axis and +-translation_mm along each."""
    r, t = float(rotation_deg), float(translation_mm)
    return SearchSpace((-r, -r, -r, -t, -t, -t), (r, r, r, t, t, t))


class FileError(OSError):
    """A file the readers (drr.read_ct, drr.Scene.load) cannot read, or whose content they refuse.

    str(): the file and the problem, naming the key or tag at fault ("ct.mha: DimSize has 2
    values, expected 3"); filename: the file or folder.
    """

    def __init__(self, message: str, filename: str = ""):
        super().__init__(message)
        self.filename = filename
        self.message = message

    def __str__(self) -> str:
        return self.message

    def __reduce__(self):  # pickled (multiprocessing) with its message and file
        return (type(self), (self.message, self.filename))
