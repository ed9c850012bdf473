# SPDX-License-Identifier: Apache-2.0
"""What the Python tests share: small CTs made here, written as MetaImage or (by pydicom) as a DICOM
series for the host tools, and drr-render run on them, so that an image of the module is compared
with the C tool's."""
import contextlib
import itertools
import os
import subprocess

import numpy as np
import pytest

import drr


def textured_hu(shape_zyx, seed=7):
    """An int16 HU volume of shape (nz, ny, nx): an ellipsoid of soft tissue in air, denser
    ellipsoids inside it and noise, so that every axis and every voxel matters."""
    nz, ny, nx = shape_zyx
    z, y, x = np.meshgrid(*(np.linspace(-1.0, 1.0, n) for n in shape_zyx), indexing="ij")
    hu = np.where(x**2 / 0.8 + y**2 / 0.6 + z**2 / 0.9 < 1.0, 40.0, -1000.0)
    hu = np.where((x - 0.3) ** 2 + (y + 0.2) ** 2 + z**2 < 0.08, 900.0, hu)
    hu = np.where((x + 0.35) ** 2 + (y - 0.1) ** 2 + (z - 0.3) ** 2 < 0.05, 400.0, hu)
    noise = np.random.default_rng(seed).normal(0.0, 30.0, shape_zyx)
    return np.where(hu > -1000.0, hu + noise, hu).astype(np.int16)


def write_metaimage(path, voxels_zyx, spacing, origin, direction=None):
    """Writes a C-ordered (nz, ny, nx) array as an uncompressed MetaImage, numbers exact (repr);
    direction: 3x3 row-major, its columns the voxel axes (TransformMatrix lists the columns)."""
    element = {np.dtype(np.int16): "MET_SHORT", np.dtype(np.float32): "MET_FLOAT"}[voxels_zyx.dtype]
    d = np.eye(3) if direction is None else np.asarray(direction, float)
    numbers = lambda values: " ".join(repr(float(v)) for v in values)
    nz, ny, nx = voxels_zyx.shape
    header = (
        "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
        "CompressedData = False\n"
        f"TransformMatrix = {numbers(d.T.ravel())}\nOffset = {numbers(origin)}\n"
        f"ElementSpacing = {numbers(spacing)}\nDimSize = {nx} {ny} {nz}\n"
        f"ElementType = {element}\nElementDataFile = LOCAL\n"
    )
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(np.ascontiguousarray(voxels_zyx).astype(voxels_zyx.dtype.newbyteorder("<")).tobytes())


def write_ct_series(folder, hu_zyx, spacing, origin, patient_position, row=(1, 0, 0), column=(0, 1, 0)):
    """A CT series written attribute by attribute with pydicom: slice k at origin + k spacing[2]
    along row x column, stored as HU + 1024 with Rescale Intercept -1024, files named in the
    reverse order of their positions (the reader sorts by position)."""
    from pydicom.dataset import Dataset, FileMetaDataset
    from pydicom.uid import CTImageStorage, ExplicitVRLittleEndian, generate_uid

    folder.mkdir()
    study, series, frame = generate_uid(), generate_uid(), generate_uid()
    normal = np.cross(row, column)
    nz, ny, nx = hu_zyx.shape
    for k in range(nz):
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID = CTImageStorage
        meta.MediaStorageSOPInstanceUID = generate_uid()
        meta.TransferSyntaxUID = ExplicitVRLittleEndian
        ds = Dataset()
        ds.file_meta = meta
        ds.is_little_endian, ds.is_implicit_VR = True, False
        ds.SOPClassUID, ds.SOPInstanceUID = CTImageStorage, meta.MediaStorageSOPInstanceUID
        ds.Modality, ds.PatientName, ds.PatientID, ds.PatientPosition = "CT", "Test^Series", "T1", patient_position
        ds.StudyInstanceUID, ds.SeriesInstanceUID, ds.FrameOfReferenceUID = study, series, frame
        ds.InstanceNumber = k + 1
        ds.ImagePositionPatient = [repr(float(v)) for v in np.array(origin) + k * spacing[2] * normal]
        ds.ImageOrientationPatient = [float(v) for v in (*row, *column)]
        ds.PixelSpacing = [spacing[1], spacing[0]]  # between rows (along j), between columns (along i)
        ds.SliceThickness = spacing[2]
        ds.Rows, ds.Columns = ny, nx
        ds.SamplesPerPixel, ds.PhotometricInterpretation = 1, "MONOCHROME2"
        ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 0
        ds.RescaleIntercept, ds.RescaleSlope = -1024, 1
        ds.PixelData = (hu_zyx[k].astype(np.int32) + 1024).astype("<u2").tobytes()
        ds.save_as(str(folder / f"CT{nz - k:03d}.dcm"), write_like_original=False)


@contextlib.contextmanager
def raises_status(status, call):
    """Expects DrrError with `status`, named as drr_status_string names it, from the C function `call`."""
    with pytest.raises(drr.DrrError) as raised:
        yield
    error = raised.value
    assert (error.status, error.call) == (status, call), str(error)
    assert error.name == drr.status_string(status).split(":")[0]


def numbers_text(values):
    return ",".join(repr(float(v)) for v in values)


@pytest.fixture
def drr_render(tmp_path):
    """Runs drr-render (DRR_RENDER_EXE, which ctest sets) with the options given and returns the
    image it wrote, float32 (rows, cols), or with out= the file it wrote there."""
    exe = os.environ.get("DRR_RENDER_EXE")
    if not exe:
        pytest.skip("DRR_RENDER_EXE is not set (ctest sets it to the build's drr-render)")
    tifffile = pytest.importorskip("tifffile")

    runs = itertools.count()

    def run(*options, out=None):
        """out: where drr-render writes (a .dcm: an RT Image), returned as it is; None: a TIFF read back."""
        path = tmp_path / f"drr-render-{next(runs)}.tif" if out is None else out
        subprocess.run([exe, *map(str, options), "-o", str(path)], check=True, capture_output=True, text=True)
        return tifffile.imread(path) if out is None else path

    return run


@pytest.fixture
def water_box_context():
    """tests/test_api.cpp's water box: 20^3 voxels of 2 mm centred on the origin, water in voxels
    5..14 on every axis (20 mm), air elsewhere; one view at gantry 0, 3 x 3 pixels of 0.3 mm."""
    n = 20
    voxels = np.full((n, n, n), -1000, np.int16)
    voxels[5:15, 5:15, 5:15] = 0
    ctx = drr.Context(threads=1, views=1, max_cols=3, max_rows=3,
                      features=drr.FEATURE_SIDDON | drr.FEATURE_TRILINEAR)
    o = -0.5 * (n - 1) * 2.0
    ctx.set_volume(voxels, (2.0, 2.0, 2.0), (o, o, o), isocenter_ct_mm=(0.0, 0.0, 0.0))
    ctx.set_view(0, drr.view_from_gantry(1000.0, 1500.0, 0.0, 3, 3, 0.3))
    return ctx
