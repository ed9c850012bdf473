# SPDX-License-Identifier: Apache-2.0
"""The host tools' readers from Python: a MetaImage file and a DICOM series written here (the
series by pydicom, another tool than ours) read into the CT the tools read, scene files into the
context the tools make, and the DRRs of both bitwise those of drr-render."""
import gc
import json
import pickle
import weakref

import numpy as np
import pytest

import drr
from conftest import numbers_text, raises_status, textured_hu, write_ct_series, write_metaimage

SHAPE_ZYX = (12, 18, 22)
SPACING = (2.0, 1.5, 2.5)  # along i, j, k
ORIGIN = (-20.0, -13.5, -14.0)
# i along y, j along -x, k along -z: cosines the MetaImage reader keeps exact.
DIRECTION = ((0.0, -1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0))
POSE = drr.Pose(2.0, -1.5, 3.0, 4.0, -2.5, 1.25)
COLS, ROWS, PIXEL = 40, 32, 1.75
# The room directions of the patient's left, posterior and superior (columns) for HFS and FFP
# (docs/conventions.md, "Frames"): HFS lies with the head toward the gantry (+y), face up (P -z).
TO_ROOM = {
    "HFS": np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], float),
    "FFP": np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], float),
}


def ct_file(tmp_path, name="ct.mha"):
    hu = textured_hu(SHAPE_ZYX)
    write_metaimage(tmp_path / name, hu, SPACING, ORIGIN, DIRECTION)
    return tmp_path / name, hu


def test_read_ct_metaimage_as_written(tmp_path):
    path, hu = ct_file(tmp_path)
    ct = drr.read_ct(path)
    assert ct.units == "hu" and ct.voxels.dtype == np.int16 and ct.shape == SHAPE_ZYX
    assert np.array_equal(ct.voxels, hu) and ct.voxels.flags.c_contiguous
    assert ct.spacing_mm == SPACING and ct.origin_mm == ORIGIN
    assert np.array_equal(ct.direction, DIRECTION)
    # Without a setup the file's frame is the room's, and the description says none was given.
    assert ct.patient_setup == "room" and "setup" in ct.description
    assert ct.calibration is None
    # The box centre: origin + D (n - 1) / 2 spacing.
    half = np.array([(n - 1) / 2 * s for n, s in zip(SHAPE_ZYX[::-1], SPACING)])
    assert np.allclose(ct.center_mm, np.array(ORIGIN) + np.array(DIRECTION) @ half, atol=1e-12)
    assert ct.voxel_point((1, 0, 0)) == pytest.approx(np.array(ORIGIN) + 2.0 * np.array(DIRECTION)[:, 0])


def test_read_ct_turns_the_file_frame_by_the_setup(tmp_path):
    path, _ = ct_file(tmp_path)
    for setup, to_room in TO_ROOM.items():
        ct = drr.read_ct(path, patient_setup=setup)
        assert ct.patient_setup == setup
        assert np.array_equal(ct.origin_mm, to_room @ ORIGIN)
        assert np.array_equal(ct.direction, to_room @ np.array(DIRECTION))
        assert np.array_equal(ct.in_ct_frame((1.0, 2.0, 3.0)), to_room @ (1.0, 2.0, 3.0))


def test_read_ct_units_and_calibration(tmp_path):
    path, hu = ct_file(tmp_path)
    mu = drr.read_ct(path, units="mu")  # int16 read as mu: converted to float, value for value
    assert mu.units == "mu" and mu.voxels.dtype == np.float32 and np.array_equal(mu.voxels, hu.astype(np.float32))
    csv = tmp_path / "curve.csv"
    csv.write_text("HU, mu_per_mm\n-1000, 0.0\n0, 0.02\n3000, 0.05\n")
    curve = np.array([[-1000.0, 0.0], [0.0, 0.02], [3000.0, 0.05]])
    assert np.array_equal(drr.read_calibration_curve(csv), curve)
    for given in (csv, str(csv), curve, curve.tolist()):
        ct = drr.read_ct(path, calibration=given)
        assert ct.voxels.dtype == np.int16 and np.array_equal(ct.calibration, curve)


def test_set_ct_is_set_volume_with_the_cts_fields(tmp_path):
    path, _ = ct_file(tmp_path)
    ct = drr.read_ct(path, patient_setup="HFS")
    view = drr.view_from_gantry(1000.0, 1500.0, 30.0, COLS, ROWS, PIXEL)
    images = []
    for set_it in ("set_ct", "set_volume"):
        ctx = drr.Context(threads=2, max_cols=COLS, max_rows=ROWS, features=drr.FEATURE_SIDDON)
        if set_it == "set_ct":
            ctx.set_ct(ct)
        else:
            ctx.set_volume(ct.voxels, ct.spacing_mm, ct.origin_mm, ct.direction, ct.center_mm)
        ctx.set_view(0, view)
        images.append(ctx.render(0, POSE))
    assert images[0].max() > 0.3 and images[0].tobytes() == images[1].tobytes()


def test_mu_water_and_air_threshold_reach_the_library(tmp_path, drr_render):
    path, _ = ct_file(tmp_path)
    ct = drr.read_ct(path, mu_water_per_mm=0.025, air_threshold_hu=-900.0)
    assert (ct.mu_water_per_mm, ct.air_threshold_hu) == (0.025, -900.0)
    ctx = drr.Context(threads=2, max_cols=COLS, max_rows=ROWS, features=drr.FEATURE_SIDDON)
    ctx.set_view(0, drr.view_from_gantry(1000.0, 1500.0, 30.0, COLS, ROWS, PIXEL))
    ctx.set_ct(drr.read_ct(path))
    default = ctx.render(0, POSE)
    ctx.set_ct(ct)
    mine = ctx.render(0, POSE)
    theirs = drr_render("--ct", path, "--mu-water", 0.025, "--air-threshold", -900, "--gantry", 30,
                        "--size", f"{COLS}x{ROWS}", "--pixel", PIXEL, "--pose", numbers_text(POSE), "--threads", 2)
    assert mine.tobytes() == theirs.tobytes() and mine.max() > default.max() * 1.2


def test_the_context_keeps_the_ct_alive(tmp_path):
    path, _ = ct_file(tmp_path)
    ctx = drr.Context(threads=2, max_cols=COLS, max_rows=ROWS, features=drr.FEATURE_SIDDON)
    ctx.set_view(0, drr.view_from_gantry(1000.0, 1500.0, 30.0, COLS, ROWS, PIXEL))
    ct = drr.read_ct(path)
    ctx.set_ct(ct)
    before = ctx.render(0, POSE)
    alive = weakref.ref(ct)
    del ct
    gc.collect()
    assert alive() is not None  # the context holds it
    junk = [np.full(SHAPE_ZYX, 3000, np.int16) for _ in range(4)]  # memory a freed CT would have left
    assert ctx.render(0, POSE).tobytes() == before.tobytes()
    # The voxels array holds its CT too, after the context let go of it.
    voxels = alive().voxels
    ctx.set_volume(junk[0], SPACING)
    del junk
    gc.collect()
    assert alive() is not None and int(voxels[0, 0, 0]) == -1000


def test_metaimage_and_scene_bitwise_drr_render(tmp_path, drr_render):
    # A scene as a clinic writes one: a setup, a calibration curve, a plan isocentre, two views of
    # other sizes, one with a beam-hardening polynomial; drr.Scene.load and drr-render --scene.
    path, _ = ct_file(tmp_path)
    scene = {
        "ct": {"file": path.name, "patient_setup": "HFS", "calibration": [[-1000, 0.0], [0, 0.019], [2000, 0.04]]},
        "isocenter_ct_mm": [-30.0, 5.0, -25.5],
        "views": [
            {"gantry_deg": 30, "sad_mm": 1000, "sid_mm": 1500, "cols": COLS, "rows": ROWS, "pixel_mm": PIXEL},
            {"gantry_deg": 300, "sad_mm": 1000, "sid_mm": 1400, "cols": 24, "rows": 36, "pixel_mm": 2.0,
             "output": {"polynomial": [0.9, 0.01]}},
        ],
        "search_space": {"rotation_deg": [4, 4, 4], "translation_mm": [8, 8, 8]},
        "methods": ["siddon", "trilinear"],
        "threads": 2,
    }
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    loaded = drr.Scene.load(tmp_path / "scene.json")
    assert loaded.ct_path == str(path) and loaded.patient_setup == "HFS"
    assert loaded.isocenter_file_mm == (-30.0, 5.0, -25.5) and len(loaded.views) == 2
    assert loaded.views[1].shape == (36, 24) and loaded.search == drr.symmetric_search(4, 8)
    assert loaded.features == drr.FEATURE_SIDDON | drr.FEATURE_TRILINEAR and loaded.radiographs == [None, None]
    assert loaded.output(1)["coefficients"] == [0.9, 0.01] and loaded.output(0)["mapping"] == drr.MAPPING_NONE
    assert np.array_equal(loaded.calibration, [[-1000, 0.0], [0, 0.019], [2000, 0.04]])
    assert (loaded.mu_water_per_mm, loaded.air_threshold_hu) == (0.0, 0.0)
    assert repr(loaded).startswith("<drr.Scene 2 view(s), CT " + str(path))
    with pytest.raises(IndexError):
        loaded.output(2)
    with pytest.raises(IndexError):
        loaded.slab_path(-1)
    assert loaded.slab_path(1) == str(tmp_path / "slab-view1.slab")
    with pytest.raises(ValueError, match="register_method"):
        loaded.config(register_method=99)
    config = loaded.config()
    assert (config["views"], config["max_cols"], config["max_rows"], config["calibration"]) == (2, COLS, 36, True)
    ct = loaded.read_ct()
    assert ct.patient_setup == "HFS" and ct.calibration is not None
    assert np.array_equal(loaded.isocenter_ct_mm(ct), TO_ROOM["HFS"] @ (-30.0, 5.0, -25.5))
    ctx = loaded.context(ct)
    for view in (0, 1):
        for method, name in ((drr.METHOD_SIDDON, "siddon"), (drr.METHOD_TRILINEAR, "trilinear")):
            mine = ctx.render(view, POSE, method)
            theirs = drr_render("--scene", tmp_path / "scene.json", "--view", view, "--pose", numbers_text(POSE),
                                "--method", name)
            assert mine.max() > 0.3 and mine.tobytes() == theirs.tobytes(), (view, name)


def test_dicom_series_from_pydicom_bitwise_drr_render(tmp_path, drr_render):
    hu = textured_hu(SHAPE_ZYX, seed=11)
    origin_lps = (-16.0, -20.0, 30.0)
    write_ct_series(tmp_path / "series", hu, SPACING, origin_lps, "FFP")
    ct = drr.read_ct(tmp_path / "series")
    # Whole HU within int16: int16 HU, as the tools keep it; the setup from Patient Position.
    assert ct.voxels.dtype == np.int16 and np.array_equal(ct.voxels, hu)
    assert ct.patient_setup == "FFP" and ct.spacing_mm == SPACING
    assert np.allclose(ct.origin_mm, TO_ROOM["FFP"] @ origin_lps, atol=1e-9)
    assert np.allclose(ct.direction, TO_ROOM["FFP"], atol=1e-12)  # an axial series: the voxel axes are L, P, S
    ctx = drr.Context(threads=2, max_cols=COLS, max_rows=ROWS, features=drr.FEATURE_SIDDON)
    ctx.set_ct(ct)
    ctx.set_view(0, drr.view_from_gantry(1000.0, 1500.0, 90.0, COLS, ROWS, PIXEL))
    mine = ctx.render(0, POSE)
    theirs = drr_render("--ct", tmp_path / "series", "--gantry", 90, "--size", f"{COLS}x{ROWS}", "--pixel", PIXEL,
                        "--pose", numbers_text(POSE), "--threads", 2)
    assert mine.max() > 0.3 and mine.tobytes() == theirs.tobytes()
    # A setup other than the series' own is refused, naming both.
    with pytest.raises(drr.FileError, match="FFP") as refused:
        drr.read_ct(tmp_path / "series", patient_setup="HFS")
    assert refused.value.filename


def test_default_scene_and_phantom():
    scene = drr.Scene.default()
    assert scene.ct_path == "" and len(scene.views) == 1 and scene.views[0].shape == (512, 512)
    assert scene.slab == drr.SlabSpec(10.0, 0.75, drr.SLAB_U16, "slab-view{view}.slab", False, 0, 0.0, 0.0, 0.0)
    assert scene.search == drr.symmetric_search(5, 10)
    assert json.loads(scene.json())["views"][0]["cols"] == 512
    assert scene.config(register_method=drr.METHOD_SIDDON)["features"] == drr.FEATURE_SIDDON | drr.FEATURE_REGISTRATION
    ct = drr.phantom_ct()
    assert ct.shape == (256, 256, 256) and ct.spacing_mm == (2.0, 2.0, 2.0) and ct.patient_setup == "room"


def test_readers_refuse_naming_the_file_and_the_key(tmp_path):
    with pytest.raises(drr.FileError) as missing:
        drr.read_ct(tmp_path / "none.mha")
    assert missing.value.filename == str(tmp_path / "none.mha") and isinstance(missing.value, OSError)
    bad = tmp_path / "bad.mha"
    bad.write_text("NDims = 2\nDimSize = 4 4\nElementType = MET_SHORT\nElementSpacing = 1 1\nElementDataFile = LOCAL\n")
    with pytest.raises(drr.FileError, match="NDims"):
        drr.read_ct(bad)
    path, _ = ct_file(tmp_path)
    (tmp_path / "typo.json").write_text(json.dumps({"ct": {"file": path.name}, "thread": 2}))
    with pytest.raises(drr.FileError, match="thread") as typo:
        drr.Scene.load(tmp_path / "typo.json")
    assert typo.value.filename == str(tmp_path / "typo.json")
    with pytest.raises(ValueError, match="HFDL"):
        drr.read_ct(path, patient_setup="HFDL")
    with pytest.raises(ValueError, match="units"):
        drr.read_ct(path, units="gray")
    with pytest.raises(ValueError, match="increase"):
        drr.read_ct(path, calibration=[(0, 0.02), (-1000, 0.0)])
    # A curve file whose HU do not increase: the file's content refused, naming it.
    (tmp_path / "bad_curve.csv").write_text("HU, mu_per_mm\n0, 0.02\n-1000, 0.0\n")
    with pytest.raises(drr.FileError, match="increase") as curve:
        drr.read_ct(path, calibration=tmp_path / "bad_curve.csv")
    assert curve.value.filename == str(tmp_path / "bad_curve.csv")
    with pytest.raises(drr.FileError, match="increase"):
        drr.read_calibration_curve(tmp_path / "bad_curve.csv")
    # Pickled (as multiprocessing sends it) with its message and file.
    again = pickle.loads(pickle.dumps(curve.value))
    assert (str(again), again.filename) == (str(curve.value), curve.value.filename)
    # Arguments of the wrong type: TypeError naming them, not a bare RuntimeError.
    ctx = drr.Context(threads=1, max_cols=COLS, max_rows=ROWS, features=drr.FEATURE_SIDDON)
    with pytest.raises(TypeError, match="drr.CT"):
        ctx.set_ct(np.zeros((4, 4, 4), np.int16))
    with pytest.raises(TypeError, match="numbers"):
        ctx.set_ct(drr.read_ct(path), isocenter_ct_mm=("a", "b", "c"))
    # A CT read through a curve needs a context with room for one; the library says so, and the
    # context keeps what it had (no volume: a render is refused as before).
    ctx.set_view(0, drr.view_from_gantry(1000.0, 1500.0, 0.0, COLS, ROWS, PIXEL))
    with raises_status(drr.ERR_UNSUPPORTED, "drr_set_volume"):
        ctx.set_ct(drr.read_ct(path, calibration=[(-1000, 0.0), (0, 0.02)]))
    with raises_status(drr.ERR_STATE, "drr_render"):
        ctx.render(0, POSE)
