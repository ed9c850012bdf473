# SPDX-License-Identifier: Apache-2.0
"""drr.Context: the binding's context with what is easier said in Python: registration with
dataclasses, a slab built with the library's own calls, a slab loaded in chunks."""
import dataclasses
import os
from typing import NamedTuple, Optional, Sequence, Tuple

import numpy as np

from . import _drr
from ._couch import CouchCorrection, couch_correction
from ._register import RegisterParams, RegisterResult
from ._types import Pose


def aligned_bytes(count: int, alignment: int = _drr.SLAB_ALIGNMENT) -> np.ndarray:
    """A new uint8 array of `count` bytes starting on an `alignment`-byte boundary (NumPy itself
    aligns to 16 bytes): the memory of a slab blob to attach."""
    raw = np.empty(count + alignment, np.uint8)
    skip = -raw.ctypes.data % alignment
    return raw[skip : skip + count]


class CouchRegistration(NamedTuple):
    """What Context.register_couch found: the registration the couch acts on, its correction, and
    for a 4-DoF couch the search of all six parameters from it whose pitch and roll are the residuals."""

    result: RegisterResult
    couch: CouchCorrection
    free: Optional[RegisterResult]  # None for a 6-DoF couch


class Context(_drr.Context):
    __doc__ = _drr.Context.__doc__

    def register(
        self, radiographs: Sequence[np.ndarray], params: Optional[RegisterParams] = None, start=Pose(), **fields
    ) -> RegisterResult:
        """Finds the pose whose DRRs of views 0 .. views-1 match `radiographs` best (drr_register),
        from `start`. radiographs: per view a float32 C-contiguous array of its shape (rows, cols),
        line integrals as the DRRs hold them (checked here: the library cannot check lengths).
        params: a RegisterParams (its defaults when None), with `fields` replacing some of its fields."""
        resolved = dataclasses.replace(params or RegisterParams(), **fields).resolved(radiographs)
        return RegisterResult.from_fields(self._register(radiographs, resolved, start))

    def register_couch(
        self,
        radiographs: Sequence[np.ndarray],
        dof: str = "6dof",
        params: Optional[RegisterParams] = None,
        start=Pose(),
        patient_support_deg: float = 0.0,
        **fields,
    ) -> CouchRegistration:
        """A registration for a couch of dof "6dof" or "4dof", as drr-register --couch makes it. For 4:
        rx and ry held at the start's (drr.couch_search_space), so that the pose found is one the
        couch can make, then a search of all six from it (no coarse stage), whose pitch and roll
        are the residuals the couch cannot correct. params.search: the scene's search space."""
        params = dataclasses.replace(params or RegisterParams(), **fields)
        held = dataclasses.replace(params, search=_drr.couch_search_space(params.search, start, dof))
        result = self.register(radiographs, held, start)
        free = None
        if dof == "4dof":
            free = self.register(radiographs, dataclasses.replace(params, coarse_method=0), result.pose)
        couch = couch_correction(result.pose, start, dof, patient_support_deg, free.pose if free else None)
        return CouchRegistration(result, couch, free)

    def build_slab(
        self, view: int, search, focal_mm: float, image_mm: float, value_type: int = _drr.SLAB_U16
    ) -> Tuple[_drr.SlabInfo, np.ndarray]:
        """Plans and builds view `view`'s slab for this context's CT with the library's calls, as
        drr-slab does without its accuracy record: every slice ray cast (slab_render_slice), the
        samples encoded (U16: scale the largest / 65535), the payload's checksum, the header.
        Returns the header's info and the blob (header and payload, 64-byte aligned), which
        attach_slab takes as it is and blob.tofile() writes as a slab file. Needs FEATURE_SIDDON
        and FEATURE_LIGHTFIELD; holds the samples as float32 while it builds."""
        info = self.slab_plan(view, search, focal_mm, image_mm, value_type)
        samples = np.empty(info.payload_shape, np.float32)
        for iu in range(info.u.count):
            for iv in range(info.v.count):
                self.slab_render_slice(info, iu, iv, out=samples[iu, iv])
        info.scale = 1.0
        largest = float(samples.max()) if samples.size else 0.0
        if value_type == _drr.SLAB_U16 and largest > 0.0:
            info.scale = largest / 65535.0
        blob = aligned_bytes(_drr.SLAB_HEADER_BYTES + info.payload_bytes)
        payload = blob[_drr.SLAB_HEADER_BYTES :]
        _drr.slab_encode_values(samples, value_type, info.scale, out=payload)
        info.payload_checksum = _drr.slab_checksum(payload)
        _drr.slab_write_header(info, out=blob[: _drr.SLAB_HEADER_BYTES])
        return info, blob

    def load_slab(self, view: int, slab, chunk_bytes: int = 1 << 20) -> None:
        """Copies a slab into the context's own buffer for view `view` (Context(slab_buffer_bytes=...))
        in chunks of chunk_bytes, as a controller streams it from its storage (drr_slab_load_begin,
        _chunk, _end): `slab` the path of a slab file, read chunk by chunk, or an object with a buffer.
        Loading detaches the view's slab first (drr_slab_load_begin); when a later step fails the
        load is closed and the view has no slab."""
        if isinstance(slab, (str, os.PathLike)):
            with open(slab, "rb") as f:
                self._load_chunks(view, os.fstat(f.fileno()).st_size, _file_chunks(f, chunk_bytes))
        else:
            data = memoryview(slab).cast("B")
            chunks = (data[at : at + chunk_bytes] for at in range(0, data.nbytes, chunk_bytes))
            self._load_chunks(view, data.nbytes, chunks)

    def _load_chunks(self, view: int, size: int, chunks) -> None:
        self.slab_load_begin(view, size)
        try:
            for chunk in chunks:
                self.slab_load_chunk(view, chunk)
            self.slab_load_end(view)
        except BaseException:
            self.detach_slab(view)
            raise


def _file_chunks(f, chunk_bytes: int):
    chunk = bytearray(chunk_bytes)
    while True:
        n = f.readinto(chunk)
        if not n:
            return
        yield memoryview(chunk)[:n]
