# SPDX-License-Identifier: Apache-2.0
"""Radiographs from Python as drr-register reads them: RT Images that drr-render writes (DCMTK)
and RT Image, DX and CR files written attribute by attribute with pydicom
(host_tools/validation/write_radiograph_pydicom.py), their pixels in the attenuation sense and
their views; a scene's radiographs checked against its views and registered."""
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import tifffile

import drr
from conftest import numbers_text, textured_hu, write_ct_series, write_metaimage

N, PIXEL = 64, 400.0 / 64
SPACING = (2.5, 2.5, 2.5)
TRUTH = drr.Pose(1.23, -0.71, 1.87, 2.63, -1.71, 1.37)
WRITER = pathlib.Path(__file__).resolve().parents[2] / "host_tools" / "validation" / "write_radiograph_pydicom.py"


def ncc(a, b):
    a, b = (np.asarray(x, np.float64).ravel() for x in (a, b))
    a, b = a - a.mean(), b - b.mean()
    return float(a @ b / np.sqrt((a @ a) * (b @ b)))


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    """A textured CT as MetaImage (the scene's, in the room's axes) and as a pydicom series (whose
    patient and study the radiograph writer copies), a scene of two views at gantry 0 and 90, and
    its DRRs at TRUTH."""
    work = tmp_path_factory.mktemp("radiographs")
    hu = textured_hu((40, 44, 48))
    origin = tuple(-0.5 * (n - 1) * s for n, s in zip(hu.shape[::-1], SPACING))
    write_metaimage(work / "ct.mha", hu, SPACING, origin)
    write_ct_series(work / "series", hu, SPACING, origin, "HFS")
    views = [{"gantry_deg": g, "sad_mm": 1000, "sid_mm": 1500, "cols": N, "rows": N, "pixel_mm": PIXEL} for g in (0, 90)]
    scene = {"ct": {"file": "ct.mha"}, "views": views, "methods": ["siddon"], "threads": 2}
    (work / "scene.json").write_text(json.dumps(scene))
    loaded = drr.Scene.load(work / "scene.json")
    ctx = loaded.context(register_method=drr.METHOD_SIDDON)
    return work, loaded, ctx, [ctx.render(k, TRUTH) for k in range(2)]


def assert_same_view(a, b):
    for field in ("source_mm", "detector_center_mm", "detector_u", "detector_v", "pixel_mm"):
        assert np.allclose(getattr(a, field), getattr(b, field), atol=1e-6), (field, a, b)
    assert a.shape == b.shape


def test_an_rt_image_of_drr_render_reads_back(setup, drr_render):
    work, scene, _, drrs = setup
    out = work / "ap.dcm"
    drr_render("--scene", work / "scene.json", "--view", 0, "--pose", numbers_text(TRUTH), out=out)
    r = drr.read_radiograph(out)
    assert (r.kind, r.path, r.view_problem, r.from_scene) == ("RT Image", str(out), "", [])
    assert r.pixels.dtype == np.float32 and r.pixels.shape == (N, N) and r.pixels.flags.c_contiguous
    assert_same_view(r.view, scene.views[0])
    # 16 bits with a rescale slope: within half a step of the largest value over 65535.
    assert np.abs(r.pixels - drrs[0]).max() <= 0.5 * drrs[0].max() / 65535 * 1.01
    assert "LOG" in r.meaning


@pytest.mark.parametrize("kind", ["rt", "rt-lin", "rt-lin-inv", "dx", "dx-m1", "cr", "cr-m1"])
def test_files_pydicom_wrote_read_in_the_attenuation_sense(setup, kind):
    work, scene, _, drrs = setup
    raw = work / "lat.raw"
    (drrs[1] / 10.0).astype("<f4").tofile(raw)  # the writer's input is Plastimatch's, in cm
    subprocess.run([sys.executable, str(WRITER), "--ct-dir", str(work / "series"), "--isocenter", "0,0,0",
                    "--raw", str(raw), "--cols", str(N), "--rows", str(N), "--pixel", repr(PIXEL), "--gantry", "90",
                    "--name", "lat", "--out-dir", str(work / "pydicom"), "--kinds", kind], check=True)
    path = work / "pydicom" / f"lat-{kind}.dcm"
    alone = drr.read_radiograph(path)
    with_scene = drr.read_radiograph(path, scene_view=scene.views[1])
    # Whatever the file's sense and scale, the pixels rise with the line integral: NCC near 1.
    assert ncc(with_scene.pixels, drrs[1]) > 0.999, with_scene.meaning
    assert np.array_equal(alone.pixels, with_scene.pixels)
    assert_same_view(with_scene.view, scene.views[1])
    if kind.startswith("rt"):
        assert alone.kind == "RT Image" and alone.view_problem == "" and with_scene.from_scene == []
        assert alone.patient_position == "HFS"  # the writer copies the CT series' (DX and CR state none)
    else:
        # A DX or CR file states no direction: alone it gives no view and says which attribute is
        # missing; with the scene's view, the direction comes from it and is named.
        assert alone.kind == kind[:2].upper() and alone.view is None and alone.view_problem
        assert with_scene.from_scene[0].startswith("the beam direction and detector axes"), with_scene.from_scene
        assert "states no room geometry" in alone.view_problem
        # The distances and pixel spacing are the file's own: a scene view of other distances
        # and pitch gives the same view (the direction alone is the scene's).
        other = drr.view_from_gantry(900.0, 1300.0, 90.0, N, N, 1.0)
        assert_same_view(drr.read_radiograph(path, scene_view=other).view, scene.views[1])


def test_a_scenes_radiographs_are_checked_and_registered(setup, drr_render):
    work, scene, ctx, _ = setup
    for k in (0, 1):
        drr_render("--scene", work / "scene.json", "--view", k, "--pose", numbers_text(TRUTH), out=work / f"v{k}.dcm")
    text = json.loads((work / "scene.json").read_text())
    for k, view in enumerate(text["views"]):
        view["radiograph"] = f"v{k}.dcm"
    (work / "with_files.json").write_text(json.dumps(text))
    with_files = drr.Scene.load(work / "with_files.json")
    assert with_files.radiographs == [str(work / "v0.dcm"), str(work / "v1.dcm")]
    radiographs = with_files.read_radiographs()
    assert [r.kind for r in radiographs] == ["RT Image"] * 2
    result = ctx.register([r.pixels for r in radiographs], measure=drr.MEASURE_GRADIENT_CORRELATION)
    error = np.array(result.pose) - np.array(TRUTH)
    assert result.trusted and np.abs(error[:3]).max() < 0.1 and np.abs(error[3:]).max() < 0.2, result
    # drr-register --couch 4dof on the same files: the same searches, the same poses and couch.
    register_exe = pathlib.Path(os.environ["DRR_RENDER_EXE"]).with_name("drr-register")
    printed = subprocess.run([str(register_exe), "--scene", str(work / "with_files.json"), "--couch", "4dof", "--json"],
                             check=True, capture_output=True, text=True).stdout
    theirs = json.loads(printed)
    mine = ctx.register_couch([r.pixels for r in radiographs], "4dof", search=with_files.search)
    assert mine.result.evaluations == theirs["evaluations"] and mine.free.evaluations == theirs["residual_search"]["evaluations"]
    for name, value in zip(drr.Pose._fields, mine.result.pose):
        assert abs(value - theirs["pose"][name]) < 5e-7, name
    for name, value in zip(drr.Pose._fields, mine.free.pose):
        assert abs(value - theirs["residual_search"]["pose"][name]) < 5e-7, name
    for name, value in theirs["couch"].items():
        assert abs(getattr(mine.couch, name) - value) < 5e-7, name
    # The files' views against a scene whose lateral imager is turned 3 degrees: refused, naming
    # the attribute that explains it; views_from_files takes the files' views instead.
    text["views"][1]["gantry_deg"] = 93
    (work / "turned.json").write_text(json.dumps(text))
    turned = drr.Scene.load(work / "turned.json")
    with pytest.raises(ValueError, match="[Gg]antry"):
        turned.read_radiographs()
    from_files = turned.read_radiographs(views_from_files=True)
    assert_same_view(from_files[1].view, scene.views[1])
    assert_same_view(from_files[1].file_view, scene.views[1])
    assert turned.views[1].source_mm != scene.views[1].source_mm  # the Scene itself is left as read
    # The context made with the files' views registers as the one made with the right scene.
    fixed = turned.context(register_method=drr.METHOD_SIDDON, views=[r.view for r in from_files])
    again = fixed.register([r.pixels for r in from_files], measure=drr.MEASURE_GRADIENT_CORRELATION)
    assert again.pose == result.pose
    # Checked, the scene's view is the one to register with; the file's stays readable.
    checked = with_files.read_radiographs([work / "v0.dcm"])
    assert_same_view(checked[0].view, scene.views[0])
    assert_same_view(checked[0].file_view, scene.views[0])
    assert len(with_files.read_radiographs(str(work / "v0.dcm"))) == 2  # one path, then the scene's second


def test_radiograph_refusals(setup, tmp_path):
    work, scene, _, _ = setup
    not_an_image = tmp_path / "notes.txt"
    not_an_image.write_text("not a radiograph")
    with pytest.raises(drr.FileError) as refused:
        drr.read_radiograph(not_an_image)
    assert refused.value.filename == str(not_an_image)
    with pytest.raises(ValueError, match="auto"):
        drr.read_radiograph(not_an_image, kind="counts")
    with pytest.raises(TypeError, match="drr.View"):
        drr.read_radiograph(not_an_image, scene_view="AP")
    # A TIFF of another size than the scene's view.
    tifffile.imwrite(tmp_path / "small.tif", np.zeros((8, 8), np.float32))
    with pytest.raises(ValueError, match="8x8 pixels"):
        scene.read_radiographs([tmp_path / "small.tif"])
    with pytest.raises(ValueError, match="3 radiographs"):
        scene.read_radiographs([tmp_path / "small.tif"] * 3)
