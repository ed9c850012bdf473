#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""The package drr in one walk, as a physicist would take it in a notebook: read a CT, render AP
and lateral DRRs, build and attach a light slab and compare its DRR with the exact one, register
two radiographs taken at an unknown setup error and print the couch correction, and draw it all.

    PYTHONPATH=build/python /usr/bin/python3 docs/examples/drr_in_python.py --figure drr_in_python.png

Without --ct it uses the embedded phantom. The radiographs are made here: Siddon DRRs of the CT
at a setup error the registration is not told, blurred and with noise added (a stand-in for the
radiographs of an imager; drr-register reads real ones, TIFF or DICOM). What it prints and draws
is what the controller's library computes: the same calls, the same bits.
"""
import argparse
import time

import numpy as np

import drr


def median_ms(call, repeats=5):
    """The median wall time of `call` in milliseconds (a shared machine: medians, not means)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times))


def blurred(image, passes=2):
    """A 3 x 3 box blur applied `passes` times, edges repeated: an imager's unsharpness."""
    for _ in range(passes):
        padded = np.pad(image, 1, mode="edge")
        image = sum(padded[r : r + image.shape[0], c : c + image.shape[1]] for r in range(3) for c in range(3)) / 9.0
    return image


def radiograph(ctx, view, truth, rng):
    """A stand-in radiograph of `view` at pose `truth`: a blurred Siddon DRR with noise of 1% of its range."""
    image = blurred(ctx.render(view, truth))
    return (image + rng.normal(0.0, 0.01 * float(image.max()), image.shape)).astype(np.float32)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ct", help="MetaImage file or DICOM series folder (default: the embedded phantom)")
    parser.add_argument("--patient-setup", default="", help="HFS, FFS, HFP or FFP (default: a series' own)")
    parser.add_argument("--size", type=int, default=256, help="detector pixels per side (400 mm at the detector)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--figure", default="drr_in_python.png", help="the PNG it draws")
    args = parser.parse_args()

    # 1. The CT, read as the host tools read it (its frame turned by the patient setup).
    ct = drr.read_ct(args.ct, patient_setup=args.patient_setup) if args.ct else drr.phantom_ct()
    print(f"CT: {ct.description}; {ct.shape[2]} x {ct.shape[1]} x {ct.shape[0]} voxels of {ct.spacing_mm} mm, "
          f"setup {ct.patient_setup}")

    # 2. Two imagers, AP (gantry 0) and lateral (gantry 90), and a context sized for them.
    n = args.size
    views = [drr.view_from_gantry(1000.0, 1500.0, gantry, n, n, 400.0 / n) for gantry in (0.0, 90.0)]
    ctx = drr.Context(threads=args.threads, views=2, max_cols=n, max_rows=n)
    ctx.set_ct(ct)  # the isocentre at the centre of the CT box
    for k, view in enumerate(views):
        ctx.set_view(k, view)
    print(f"context: {ctx.bytes / 2**20:.1f} MiB, {ctx.threads} threads")
    planned = drr.Pose()
    lateral = ctx.render(1, planned)

    # 3. A light slab for the AP view over the search space, built with the library's own calls,
    # attached without a copy; its DRR against the exact one at a pose of the search space that is
    # none of the slab's own (at the plan its samples are the pixels' rays, and it is exact).
    search = drr.symmetric_search(5.0, 10.0)
    at_isocentre_mm = 400.0 / n * 1000.0 / 1500.0  # a pixel's size at the isocentre (SAD / SID)
    start = time.perf_counter()
    info, blob = ctx.build_slab(0, search, focal_mm=10.0, image_mm=at_isocentre_mm)
    built_s = time.perf_counter() - start
    ctx.attach_slab(0, blob)
    probe = drr.Pose(2.5, -2.0, 3.0, 6.0, -4.0, 3.0)
    exact, light_field = (ctx.render(0, probe, method) for method in (drr.METHOD_SIDDON, drr.METHOD_LIGHTFIELD))
    difference = light_field - exact
    peak = float(exact.max())
    psnr = 20.0 * np.log10(peak / np.sqrt(np.mean(difference.astype(np.float64) ** 2)))
    print(f"light slab: {info.payload_bytes / 2**20:.0f} MiB, built in {built_s:.1f} s; "
          f"its AP DRR against Siddon at {tuple(probe)}: PSNR {psnr:.1f} dB, "
          f"largest error {np.abs(difference).max():.3f} of {peak:.2f}")
    for name, method in (("siddon", drr.METHOD_SIDDON), ("trilinear", drr.METHOD_TRILINEAR),
                         ("light field", drr.METHOD_LIGHTFIELD)):
        print(f"  {name:11s} {n}^2 DRR: {median_ms(lambda: ctx.render(0, planned, method)):7.2f} ms (median of 5)")

    # 4. Two radiographs at a setup error the registration is not told, registered from the plan.
    truth = drr.Pose(1.37, -0.83, 2.21, 4.3, -3.1, 2.65)  # off the optimiser's grid of halved steps
    rng = np.random.default_rng(2026)
    radiographs = [radiograph(ctx, k, truth, rng) for k in range(2)]
    result = ctx.register(radiographs, search=search, start=planned)
    error = np.array(result.pose) - np.array(truth)
    print(f"registration: {result.outcome_name}, NCC {result.similarity:.4f}, {result.evaluations} evaluations "
          f"in {result.seconds:.2f} s; {'trusted' if result.trusted else 'doubted: ' + ', '.join(result.doubt_names)}")
    print("  found  " + ", ".join(f"{f} {v:+.2f}" for f, v in zip(drr.Pose._fields, result.pose)))
    print("  truth  " + ", ".join(f"{f} {v:+.2f}" for f, v in zip(drr.Pose._fields, truth)))
    print(f"  error: rotations within {np.abs(error[:3]).max():.3f} deg, translations within {np.abs(error[3:]).max():.3f} mm")
    print("  " + drr.couch_correction(result.pose, planned, "6dof").summary)
    print("  " + drr.couch_correction(result.pose, planned, "4dof").summary)
    residual = radiographs[1] - ctx.render(1, result.pose)

    draw(args.figure, exact, light_field, difference, psnr, lateral, radiographs[1], residual)
    print(f"figure: {args.figure}")


def draw(path, ap, light_field, difference, psnr, lateral, radiograph_lateral, residual):
    import matplotlib

    matplotlib.use("Agg")  # files only: no display needed
    import matplotlib.pyplot as plt

    grey = dict(cmap="gray", vmin=0.0, vmax=float(max(ap.max(), lateral.max())))
    fig, axes = plt.subplots(2, 3, figsize=(12, 8.4), constrained_layout=True)
    panels = [
        (ap, "AP DRR, Siddon (a pose of the search space)", grey),
        (light_field, "AP DRR, light field (the same pose)", grey),
        (difference, f"light field - Siddon (PSNR {psnr:.1f} dB)", None),
        (lateral, "lateral DRR, Siddon (the plan)", grey),
        (radiograph_lateral, "lateral radiograph (setup error)", grey),
        (residual, "radiograph - DRR at the registered pose", None),
    ]
    for axis, (image, title, style) in zip(axes.ravel(), panels):
        if style is None:
            limit = float(np.abs(image).max()) or 1.0
            shown = axis.imshow(image, cmap="RdBu_r", vmin=-limit, vmax=limit)
            fig.colorbar(shown, ax=axis, shrink=0.8, label="line integral")
        else:
            axis.imshow(image, **style)
        axis.set_title(title, fontsize=11)
        axis.set_xticks([])
        axis.set_yticks([])
    # Drawn, then written in 256 colours with Pillow (matplotlib's own dependency): half the
    # bytes of a full-colour PNG for the docs; the colour bars come out in steps.
    from PIL import Image

    fig.set_dpi(80)
    fig.canvas.draw()
    Image.fromarray(np.asarray(fig.canvas.buffer_rgba())).convert("RGB").quantize(256).save(path, optimize=True)
    plt.close(fig)


if __name__ == "__main__":
    main()
