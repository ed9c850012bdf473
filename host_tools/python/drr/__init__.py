# SPDX-License-Identifier: Apache-2.0
"""drr: Digitally Reconstructed Radiographs in fixed memory, from Python.

The C API (drr.h, the contract) through a thin binding, drr._drr: a Context owns its 64-byte
aligned memory, borrows the CT's voxels as a NumPy array holds them and renders into NumPy arrays,
with no copy and no per-pixel work in Python, so its images are bitwise those of the C calls.
Every status other than DRR_OK raises DrrError (status, name, call), and the call changed nothing.
The host tools' readers come with it: read_ct (MetaImage, DICOM series), read_radiograph (DICOM
RT Image, DX, CR; TIFF), Scene.load (scene files),
whose CTs and contexts are the tools' own; a file they refuse raises FileError naming it.
drr.h's constants are here with the DRR_ prefix dropped: drr.FEATURE_SIDDON, drr.ERR_THREAD, ...
"""
from . import _drr
from ._couch import CouchCorrection, couch_correction
from ._context import Context, CouchRegistration, aligned_bytes
from ._drr import (
    SlabAxis,
    SlabInfo,
    View,
    calibrated_mu,
    compiled_features,
    couch_search_space,
    release_thread,
    slab_checksum,
    slab_encode_values,
    slab_read_header,
    slab_write_header,
    status_string,
    version,
    view_from_gantry,
)
from ._drr import CT, Radiograph, read_calibration_curve
from ._register import RegisterParams, RegisterResult
from ._scene import Scene, SlabSpec, phantom_ct, read_ct, read_radiograph
from ._types import DrrError, FileError, Pose, SearchSpace, symmetric_search

globals().update({name: value for name, value in vars(_drr).items() if name.isupper()})

__version__ = f"{_drr.VERSION_MAJOR}.{_drr.VERSION_MINOR}.{_drr.VERSION_PATCH}"
