# SPDX-License-Identifier: Apache-2.0
"""Registration from Python: a known pose recovered from radiographs rendered at it, the result's
fields and names, the parameters passed as given, and the refusals."""
import dataclasses
import threading

import numpy as np
import pytest

import drr
from conftest import raises_status, textured_hu

N = 64
TRUTH = drr.Pose(1.23, -0.71, 1.87, 2.63, -1.71, 1.37)  # off the optimiser's grid of halved steps


@pytest.fixture(scope="module")
def scene():
    """Two oblique views (+-45 degrees) of a textured CT and its radiographs at TRUTH (Siddon)."""
    ctx = drr.Context(threads=2, views=2, max_cols=N, max_rows=N,
                      features=drr.FEATURE_SIDDON | drr.FEATURE_REGISTRATION, histogram_bins=32)
    hu = textured_hu((48, 52, 56))
    ctx.set_volume(hu, (2.5, 2.5, 2.5))
    for k, gantry in enumerate((-45.0, 45.0)):
        ctx.set_view(k, drr.view_from_gantry(1000.0, 1500.0, gantry, N, N, 400.0 / N))
    return ctx, [ctx.render(k, TRUTH) for k in range(2)], hu


def test_a_known_pose_is_recovered(scene):
    ctx, radiographs, _ = scene
    result = ctx.register(radiographs, measure=drr.MEASURE_GRADIENT_CORRELATION)
    error = np.array(result.pose) - np.array(TRUTH)
    assert np.abs(error[:3]).max() < 0.05 and np.abs(error[3:]).max() < 0.1, result
    assert isinstance(result.pose, drr.Pose)
    assert (result.outcome, result.outcome_name) == (drr.REGISTER_CONVERGED, "converged")
    assert result.trusted and result.doubts == 0 and result.doubt_names == ()
    assert result.similarity > 0.99
    assert 0 < result.evaluations <= 1000 and result.drrs == 2 * result.evaluations
    assert result.levels == 3 and result.level == 0 and result.probed == 1  # firmness measured: the tools' default
    assert result.seconds > 0.0  # the binding's clock
    assert result.weak_names == tuple(name for k, name in enumerate(drr.Pose._fields) if result.weak >> k & 1)


def test_the_budgets_and_doubts_come_back_named(scene):
    ctx, radiographs, _ = scene
    few = ctx.register(radiographs, max_evaluations=20)
    assert (few.outcome_name, few.evaluations, few.probed) == ("evaluation_budget", 20, 0)
    assert few.doubts & drr.DOUBT_OUTCOME and "outcome" in few.doubt_names and not few.trusted
    bounded = ctx.register(radiographs, search=drr.symmetric_search(0.5, 1.0), max_evaluations=400)
    assert bounded.at_bound != 0 and set(bounded.at_bound_names) <= set(drr.Pose._fields)
    flat = ctx.register([np.ones((N, N), np.float32)] * 2)
    assert flat.outcome_name == "degenerate" and flat.pose == drr.Pose()


def test_masks_are_passed_per_view(scene):
    ctx, radiographs, _ = scene
    params = drr.RegisterParams(max_evaluations=40)
    plain = ctx.register(radiographs, params)
    ones = ctx.register(radiographs, params, masks=[np.ones((N, N), np.uint8), None])
    assert dataclasses.replace(ones, seconds=0.0) == dataclasses.replace(plain, seconds=0.0)
    half = np.ones((N, N), np.uint8)
    half[:, : N // 2] = 0
    masked = ctx.register(radiographs, params, masks=[half, None])
    assert masked.similarity != plain.similarity


def test_parameters_given_as_a_dataclass_are_not_changed(scene):
    ctx, radiographs, _ = scene
    params = drr.RegisterParams(max_evaluations=30, firmness=None)
    ctx.register(radiographs, params)
    assert params == drr.RegisterParams(max_evaluations=30, firmness=None)
    assert dataclasses.replace(params).resolved(radiographs).views == 2


def test_register_refusals(scene):
    ctx, radiographs, _ = scene
    good = radiographs[0]
    with pytest.raises(ValueError, match=r"radiograph 1: shape \(64, 64\) expected"):
        ctx.register([good, good[:, :32].copy()])
    with pytest.raises(ValueError, match="float32"):
        ctx.register([good, good.astype(np.float64)])
    with pytest.raises(ValueError, match="C-contiguous"):
        ctx.register([good, good.T])
    with pytest.raises(ValueError, match="at least one array per view"):
        ctx.register([good], views=2)
    with pytest.raises(ValueError, match="mask 0"):
        ctx.register(radiographs, masks=[np.ones((N, N), bool), None])
    nan = good.copy()
    nan[3, 4] = np.nan
    with raises_status(drr.ERR_NOT_FINITE, "drr_register"):
        ctx.register([good, nan])
    with raises_status(drr.ERR_ARGUMENT, "drr_register"):
        ctx.register(radiographs, max_evaluations=0)
    with raises_status(drr.ERR_ARGUMENT, "drr_register"):
        ctx.register([], views=0)
    with raises_status(drr.ERR_CAPACITY, "drr_register"):
        ctx.register(radiographs * 2)
    with raises_status(drr.ERR_UNSUPPORTED, "drr_register"):  # firmness with mutual information
        ctx.register(radiographs, measure=drr.MEASURE_MUTUAL_INFORMATION, firmness=True)
    with raises_status(drr.ERR_UNSUPPORTED, "drr_register"):
        ctx.register(radiographs, method=drr.METHOD_TRILINEAR)
    errors = []
    thread = threading.Thread(target=lambda: errors.append(pytest.raises(drr.DrrError, ctx.register, radiographs)))
    thread.start()
    thread.join()
    assert errors[0].value.status == drr.ERR_THREAD


def test_without_registration_configured(scene):
    _, radiographs, hu = scene
    ctx = drr.Context(threads=2, views=2, max_cols=N, max_rows=N, features=drr.FEATURE_SIDDON)
    ctx.set_volume(hu, (2.5, 2.5, 2.5))
    with raises_status(drr.ERR_UNSUPPORTED, "drr_register"):
        ctx.register(radiographs)


def test_couch_correction_undoes_the_pose():
    # A pure shift is undone by the opposite table-top shift; a turn about the vertical by the
    # opposite couch rotation (IEC: positive counter-clockwise seen from above, as rz).
    shift = drr.couch_correction(drr.Pose(0, 0, 0, 2.5, -1.0, 4.0))
    assert (shift.lateral_mm, shift.longitudinal_mm, shift.vertical_mm) == (-2.5, 1.0, -4.0)
    assert (shift.rotation_deg, shift.pitch_deg, shift.roll_deg, shift.dof) == (0.0, 0.0, 0.0, 6)
    turn = drr.couch_correction(drr.Pose(0, 0, 3.0, 0, 0, 0))
    assert turn.rotation_deg == pytest.approx(-3.0, abs=1e-12) and turn.summary.startswith("couch: lat")
    # A 4-DoF couch makes the same rotation and translations and leaves the pitch and roll a
    # 6-DoF couch would make, as residuals.
    six = drr.couch_correction(TRUTH)
    four = drr.couch_correction(TRUTH, dof="4dof")
    assert (four.dof, four.pitch_deg, four.roll_deg) == (4, 0.0, 0.0)
    assert (four.rotation_deg, four.lateral_mm) == (six.rotation_deg, six.lateral_mm)
    assert (four.residual_pitch_deg, four.residual_roll_deg) == pytest.approx((six.pitch_deg, six.roll_deg), abs=1e-12)
    assert "cannot correct" in four.summary
    with pytest.raises(ValueError, match="4dof or 6dof"):
        drr.couch_correction(TRUTH, dof="5dof")
    # A 4-DoF couch's search holds rx and ry at the start's; the rest keep the scene's bounds.
    search = drr.symmetric_search(5, 10)
    assert drr.couch_search_space(search, dof="6dof") == search
    four_dof = drr.couch_search_space(search, (1.0, -2.0, 0, 0, 0, 0), "4dof")
    assert four_dof.lo == (1.0, -2.0, -5.0, -10.0, -10.0, -10.0) and four_dof.hi == (1.0, -2.0, 5.0, 10.0, 10.0, 10.0)
    with pytest.raises(ValueError, match="rx_deg"):
        drr.couch_search_space(search, (7.0, 0, 0, 0, 0, 0), "4dof")
    with pytest.raises(ValueError):
        drr.couch_correction((0, 0, float("nan"), 0, 0, 0))
    with pytest.raises(TypeError, match="numbers"):
        drr.couch_correction("abcdef")


def test_register_couch_four_dof_reports_the_tilt_it_leaves(scene):
    # TRUTH is tilted (rx 1.23, ry -0.71): a 4-DoF couch's search holds rx and ry at the start's,
    # and the search of all six from there finds the tilt, which it reports as residuals. At 128^2:
    # the free search starts again at the coarsest level (binned 4 x 4), which 64^2 makes too
    # coarse to find it from the held pose (it ends 3.9 degrees off, at a lower similarity).
    _, _, hu = scene
    n = 128
    ctx = drr.Context(threads=2, views=2, max_cols=n, max_rows=n, features=drr.FEATURE_SIDDON | drr.FEATURE_REGISTRATION)
    ctx.set_volume(hu, (2.5, 2.5, 2.5))
    for k, gantry in enumerate((-45.0, 45.0)):
        ctx.set_view(k, drr.view_from_gantry(1000.0, 1500.0, gantry, n, n, 400.0 / n))
    radiographs = [ctx.render(k, TRUTH) for k in range(2)]
    four = ctx.register_couch(radiographs, "4dof", measure=drr.MEASURE_GRADIENT_CORRELATION)
    assert four.result.pose.rx_deg == 0.0 and four.result.pose.ry_deg == 0.0
    error = np.array(four.free.pose) - np.array(TRUTH)
    assert np.abs(error[:3]).max() < 0.25 and np.abs(error[3:]).max() < 0.25, four.free
    tilt = drr.couch_correction(TRUTH)  # a 6-DoF couch's pitch and roll at the truth
    assert (four.couch.dof, four.couch.pitch_deg, four.couch.roll_deg) == (4, 0.0, 0.0)
    assert (four.couch.residual_pitch_deg, four.couch.residual_roll_deg) == pytest.approx(
        (tilt.pitch_deg, tilt.roll_deg), abs=0.25)
    assert abs(four.couch.residual_pitch_deg) > 0.5 and "cannot correct" in four.couch.summary
    # Without the free search's pose the residuals are the held pose's own: none.
    held = drr.couch_correction(four.result.pose, dof="4dof")
    assert (held.residual_pitch_deg, held.residual_roll_deg) == (0.0, 0.0)
    six = ctx.register_couch(radiographs, "6dof", measure=drr.MEASURE_GRADIENT_CORRELATION)
    assert six.free is None and six.couch == drr.couch_correction(six.result.pose)
