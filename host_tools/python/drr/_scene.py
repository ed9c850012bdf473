# SPDX-License-Identifier: Apache-2.0
"""drr.read_ct, drr.read_radiograph and drr.Scene: the host tools' readers (drr._drr.CT,
drr._drr.Radiograph, drr._drr.Scene), with a context made from a scene as drr-render and
drr-register make theirs."""
import dataclasses
import os
from typing import Optional, Sequence, Union

from . import _drr
from ._context import Context

PathLike = Union[str, "os.PathLike[str]"]


def read_ct(
    path: PathLike,
    units: str = "hu",
    patient_setup: str = "",
    calibration=None,
    mu_water_per_mm: float = 0.0,
    air_threshold_hu: float = 0.0,
) -> _drr.CT:
    """Reads a CT as the host tools do (drr-render --ct): a MetaImage file (.mha, .mhd) or a folder
    holding one DICOM CT series (any orientation; RT Structure Sets and the like beside it skipped).

    units: what the file's voxels hold, "hu" or "mu" (per mm); a series is always HU.
    patient_setup: "HFS", "FFS", "HFP" or "FFP"; "" = a series' Patient Position, and the room frame
        for a MetaImage file. The CT frame is the file's frame turned by it (docs/conventions.md).
    calibration: a HU-to-mu curve, a CSV file's path or (hu, mu_per_mm) points; the voxels stay
        int16 HU and the library reads them through it (a Context made with calibration=True).
    mu_water_per_mm, air_threshold_hu: the linear formula's (0: the library defaults).

    int16 HU is kept as it is; float HU becomes int16 when no voxel loses anything, else mu by the
    linear formula (docs/tools.md). Raises drr.FileError naming the file and the key or tag at
    fault, ValueError for an unknown units or setup name or a bad curve.
    """
    return _drr.CT(path, units, patient_setup, calibration, mu_water_per_mm, air_threshold_hu)


def phantom_ct() -> _drr.CT:
    """The embedded default phantom the tools use without a CT: a chest of 256^3 voxels of 2 mm, int16 HU."""
    return _drr.CT(None)


def read_radiograph(path: PathLike, kind: str = "auto", scene_view: Optional[_drr.View] = None) -> _drr.Radiograph:
    """Reads a radiograph as drr-register does: a DICOM RT Image, DX or CR file (the Modality LUT
    applied, then turned by its Pixel Intensity Relationship and Sign, or its Photometric
    Interpretation, so that more attenuation is larger), or a TIFF of line integrals.

    kind: "auto" (the file says what its pixels hold), "line-integral" or "intensity" (-log taken).
    scene_view: the view a scene has for it, which supplies what the file lacks (a DX or CR
        file's direction always; an RT Image's missing angles or distances), each named in
        Radiograph.from_scene. Without it a file that needs it gives view None and says why
        (Radiograph.view_problem). Scene.read_radiographs also checks the file's view against
        the scene's.
    Raises drr.FileError naming the file and the attribute at fault (docs/tools.md, DICOM).
    """
    return _drr.Radiograph(path, kind, scene_view)


@dataclasses.dataclass(frozen=True)
class SlabSpec:
    """How a scene's light slabs are sampled and stored ("slab" in a scene file, docs/tools.md)."""

    focal_mm: float
    image_mm: float
    value_type: int  # SLAB_U16, SLAB_F16 or SLAB_F32
    file: str  # where drr-slab writes view k's slab: "{view}" replaced by k (Scene.slab_path)
    loaded: bool  # the controller copies slabs into the context (else it borrows them)
    fit_supersample: int
    target_psnr_db: float
    target_worst_psnr_db: float
    target_max_error: float


class Scene(_drr.Scene):
    """A scene (one CT, its isocentre, the imagers, the search space, the methods): a scene file
    read as the host tools read it (--scene FILE), or their default scene."""

    @classmethod
    def load(cls, path: PathLike) -> "Scene":
        """Reads a scene file; drr.FileError names the file and the key at fault (unknown keys too)."""
        return cls(os.fspath(path))

    @classmethod
    def default(cls) -> "Scene":
        """The tools' default scene: the phantom, one view at gantry 0 of 512^2 pixels, +-5 deg, +-10 mm."""
        return cls(None)

    @property
    def slab(self) -> SlabSpec:
        return SlabSpec(*self._slab)

    def context(
        self,
        ct: Optional[_drr.CT] = None,
        slab_bytes: int = 0,
        register_method: Optional[int] = None,
        views: Optional[Sequence[_drr.View]] = None,
    ) -> Context:
        """A context as the tools make one for the scene: its configuration (Scene.config; with
        register_method, drr-register's), the CT (read_ct() when None) at the scene's isocentre,
        every view with its output. views: instead of the scene's, as drr-register takes the
        radiographs' own (Scene.read_radiographs(views_from_files=True): [r.view for r in them]);
        view k keeps the scene's output where the scene has a view k."""
        if ct is None:
            ct = self.read_ct()
        config = self.config(slab_bytes, register_method)
        views = list(self.views if views is None else views)
        if views:
            config.update(views=len(views), max_cols=max(v.cols for v in views), max_rows=max(v.rows for v in views))
        ctx = Context(**config)
        ctx.set_ct(ct, self.isocenter_ct_mm(ct))
        for k, view in enumerate(views):
            ctx.set_view(k, view)
            if k < len(self.views):
                ctx.set_view_output(k, **self.output(k))
        return ctx
