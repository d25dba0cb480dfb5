#!/usr/bin/env python3
"""Where dmesh and Mitsuba differ: dmesh's settings against one Mitsuba reference.

    sweep.py VENV_PYTHON DMESH SCENE MODE WORK [--source DIR] [--size WxH]
             [--variant "ARGS"]... [--map]

Renders (or reuses WORK/mitsuba-MODE.exr, written by a previous sweep or by
``compare.py --save-images``) the Mitsuba reference of compare.py for MODE
(direct or interreflection), then for each variant (extra ``dmesh run``
arguments; default: a set of finer meshes, more gather rays and smaller
patches) runs dmesh into WORK/sweep-N and prints the block statistics of
compare.py for its ``shaded`` image and for its ``reference`` image (``dmesh
view --mode reference``: exact direct light at every pixel sample plus the
solution's interpolated indirect light), which separates the mesh's
interpolation error from the radiometry. ``--map`` prints the signed per-block
differences (percent, ``.`` for skipped blocks). Not part of ctest: it is the
investigation behind the table in README.md.
"""

import argparse
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True
sys.path.insert(0, HERE)
import compare  # noqa: E402

DEFAULT_VARIANTS = {
    "direct": ["", "--max-edge-rel 0.02", "--max-edge-rel 0.01"],
    "interreflection": ["", "--max-edge-rel 0.02", "--gather-rays 16", "--gather-rays 64",
                        "--patch-size-rel 0.05", "--gather-rays 16 --max-edge-rel 0.02",
                        "--gather-rays 64 --patch-size-rel 0.05 --max-edge-rel 0.02"],
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("python")
    ap.add_argument("dmesh")
    ap.add_argument("scene")
    ap.add_argument("mode", choices=sorted(compare.THRESHOLDS))
    ap.add_argument("work")
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(HERE)))
    ap.add_argument("--size", default="128x128")
    ap.add_argument("--variant", action="append", help="extra dmesh run arguments")
    ap.add_argument("--map", action="store_true")
    args = ap.parse_args()
    compare.reexec_in_venv(args.python)

    import numpy as np
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    import export_mitsuba
    compare.np, compare.mi, compare.export_mitsuba = np, mi, export_mitsuba

    size = tuple(int(s) for s in args.size.split("x"))
    source, work = os.path.abspath(args.source), os.path.abspath(args.work)
    dmesh = os.path.abspath(args.dmesh)
    os.makedirs(work, exist_ok=True)
    sdir = os.path.join(source, "scenes", args.scene)
    scene = export_mitsuba.load_obj(os.path.join(sdir, f"{args.scene}.obj"))
    camera = export_mitsuba.load_camera(os.path.join(sdir, "camera.json"))
    ms = compare.MitsubaScene(scene, camera, size)
    interior, emitter_pixels = ms.surface_mask()

    ref_path = os.path.join(work, f"mitsuba-{args.mode}.exr")
    if os.path.exists(ref_path):
        ref = np.array(mi.Bitmap(ref_path), dtype=np.float64)[..., :3]
        print(f"reference: {ref_path}")
    else:
        spp = compare.START_SPP[args.mode]
        depth = compare.MAX_DEPTH[args.mode]
        a, ta = ms.render(depth, spp, 1)
        b, tb = ms.render(depth, spp, 2)
        ref = 0.5 * (a + b)
        mi.Bitmap(ref.astype(np.float32)).write(ref_path)
        print(f"reference: Mitsuba 2 x {spp} spp, {ta + tb:.1f} s -> {ref_path}")
    lum = compare.luminance(ref)
    p99 = float(np.percentile(lum[~emitter_pixels], 99))
    keep = interior & (compare.block_means(lum) >= 0.01 * p99)
    bm = compare.block_means(lum)

    def stats(label, img):
        bd = compare.block_means(compare.luminance(img))
        signed = (bd[keep] - bm[keep]) / bm[keep]
        d = np.abs(signed)
        print(f"  {label:10s} blocks {keep.sum()}: mean {100 * d.mean():.3f}%  "
              f"signed {100 * signed.mean():+.3f}%  p95 {100 * np.percentile(d, 95):.3f}%  "
              f"max {100 * d.max():.2f}%")
        if args.map:
            with np.errstate(all="ignore"):
                s = np.where(keep, (bd - bm) / bm * 100, np.nan)
            for row in s:
                print("    " + " ".join("   .  " if np.isnan(v) else f"{v:+6.2f}" for v in row))

    for i, var in enumerate(args.variant or DEFAULT_VARIANTS[args.mode]):
        out = os.path.join(work, f"sweep-{args.mode}-{i}")
        cmd = [dmesh, "run", f"scenes/{args.scene}/{args.scene}.obj", "-o", out,
               "--size", f"{size[0]}x{size[1]}", "-q"] + var.split()
        if args.mode == "direct" and "--bounces" not in var:
            cmd += ["--bounces", "0"]
        subprocess.run(cmd, cwd=source, check=True)
        subprocess.run([dmesh, "view", os.path.join(out, "solved.ply"), "--mode", "reference",
                        "-o", os.path.join(out, "reference.exr"), "--size",
                        f"{size[0]}x{size[1]}", "--spp", "16", "-q"], cwd=source, check=True)
        print(f"dmesh run {var or '(defaults)'}" + (" --bounces 0" if args.mode == "direct" else ""))
        stats("shaded", np.array(mi.Bitmap(os.path.join(out, "shaded.exr")), np.float64)[..., :3])
        stats("reference", np.array(mi.Bitmap(os.path.join(out, "reference.exr")),
                                    np.float64)[..., :3])
    return 0


if __name__ == "__main__":
    sys.exit(main())
