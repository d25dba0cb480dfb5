#!/usr/bin/env python3
"""Whole-image figures of dmesh images against a cached Mitsuba 3 reference.

    whole_image.py VENV_PYTHON reference SCENE MODE CACHE [--size WxH] [--spp N]
                   [--crop X,Y,W,H [--parts K]]
    whole_image.py VENV_PYTHON figures SCENE MODE CACHE IMAGE.exr... [--size WxH]
                   [--crop X,Y,W,H ...]

``reference`` renders the Mitsuba reference of compare.py for SCENE and MODE
(direct: path max_depth 2; interreflection: max_depth -1) at WxH as two halves
of N spp with different seeds (compare.REF_SAMPLER: the ldsampler for direct
light, multijitter with interreflection), and writes into CACHE the mean
(``SCENE-MODE-WxH.exr``), the two halves' whole-image difference (their noise)
and the emitter and interior-block masks (``SCENE-WxH-mask.npz``, from the aov
render of compare.py). A reference of 256x256 at thousands of spp takes minutes:
render it once and reuse it.

``figures`` prints, for each dmesh image (linear radiance, e.g. ``shaded.exr``
or ``reference.exr`` of ``dmesh run``), the whole-image figures of compare.py
(``whole_image_figures``): relative RMS over all non-emitter pixels, and over
8x8 blocks with no emitter pixel (silhouettes, creases and contacts included)
the mean, 95th percentile and worst relative block difference; and the mean
over the interior blocks that compare.py's ctest thresholds use.

``--crop X,Y,W,H`` (pixels of the WxH image, multiples of 8; repeatable) is for
the few blocks that decide the worst figure, where a whole-image reference at a
few hundred spp is too noisy: ``reference --crop`` renders only that window (the
same pixels and rays as in the whole image, hdrfilm's crop window) as K parts
(``--parts``, default 4) of N spp each with different seeds, and writes their
mean (``SCENE-MODE-WxH-crop-X-Y-W-H.exr``) and, per 8x8 block, the standard
error of the mean over the parts relative to the block's mean (``.json``).
``figures --crop`` (repeatable) puts each such window into the whole-image
reference before the figures, and prints every block of the window: the dmesh
and reference block means, their relative difference and the reference's
standard error there.
"""

import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True
sys.path.insert(0, HERE)
import compare  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("python")
    ap.add_argument("what", choices=["reference", "figures"])
    ap.add_argument("scene")
    ap.add_argument("mode", choices=list(compare.THRESHOLDS))
    ap.add_argument("cache")
    ap.add_argument("images", nargs="*")
    ap.add_argument("--size", default="256x256")
    ap.add_argument("--spp", type=int, default=1024,
                    help="per half (a power of 4 for the ldsampler)")
    ap.add_argument("--crop", action="append", default=[],
                    help="X,Y,W,H: a window of the image (multiples of 8); repeatable")
    ap.add_argument("--parts", type=int, default=4,
                    help="reference --crop: renders of --spp each, with different seeds")
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(HERE)))
    args = ap.parse_args()
    crops = []
    for c in args.crop:
        try:
            crop = tuple(int(v) for v in c.split(","))
            assert len(crop) == 4 and all(v % compare.BLOCK == 0 for v in crop) and \
                min(crop[2:]) > 0
        except (ValueError, AssertionError):
            ap.error(f"--crop must be X,Y,W,H in multiples of {compare.BLOCK}, got {c}")
        crops.append(crop)
    if args.parts < 2:
        ap.error("--parts must be at least 2")
    compare.reexec_in_venv(args.python)
    import numpy as np
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    import export_mitsuba
    compare.np, compare.mi, compare.export_mitsuba = np, mi, export_mitsuba

    size = tuple(int(s) for s in args.size.lower().split("x"))
    tag = f"{size[0]}x{size[1]}"
    os.makedirs(args.cache, exist_ok=True)
    ref_path = os.path.join(args.cache, f"{args.scene}-{args.mode}-{tag}.exr")
    mask_path = os.path.join(args.cache, f"{args.scene}-{tag}-mask.npz")
    scene_dir = os.path.join(args.source, "scenes", args.scene)

    def crop_path(crop):
        return os.path.join(args.cache, f"{args.scene}-{args.mode}-{tag}-crop-"
                            f"{'-'.join(str(v) for v in crop)}.exr")

    for crop in crops if args.what == "reference" else []:
        if crop[0] + crop[2] > size[0] or crop[1] + crop[3] > size[1]:
            sys.exit(f"whole_image.py: crop {crop} is not inside {tag}")
        scene = export_mitsuba.load_obj(os.path.join(scene_dir, f"{args.scene}.obj"))
        camera = export_mitsuba.load_camera(os.path.join(scene_dir, "camera.json"))
        ms = compare.MitsubaScene(scene, camera, size, crop)
        depth = compare.MAX_DEPTH[args.mode]
        sampler = compare.REF_SAMPLER[args.mode]
        parts, seconds = [], 0.0
        for k in range(args.parts):
            # Seeds apart from the whole-image halves' (1 and 2).
            img, t = ms.render(depth, args.spp, 101 + k, sampler)
            parts.append(img)
            seconds += t
        parts = np.array(parts)
        ref = parts.mean(axis=0)
        bm = np.array([compare.block_means(compare.luminance(p)) for p in parts])
        mean = bm.mean(axis=0)
        # Standard error of the mean of the parts, relative to the block's mean.
        sem = bm.std(axis=0, ddof=1) / np.sqrt(args.parts) / np.maximum(mean, 1e-300)
        out = crop_path(crop)
        mi.Bitmap(ref.astype(np.float32)).write(out)
        with open(out + ".json", "w") as f:
            json.dump({"crop": list(crop), "spp": args.parts * args.spp, "parts": args.parts,
                       "sampler": sampler, "seconds": seconds,
                       "block_rel_sem": sem.tolist()}, f, indent=1)
        print(f"{out}: {args.parts} x {args.spp} spp in {seconds:.1f} s; relative standard "
              f"error of the 8x8 block means: mean {100 * sem.mean():.3f}%, worst "
              f"{100 * sem.max():.3f}%", flush=True)
    if args.what == "reference" and crops:
        return 0
    if args.what == "reference":
        scene = export_mitsuba.load_obj(os.path.join(scene_dir, f"{args.scene}.obj"))
        camera = export_mitsuba.load_camera(os.path.join(scene_dir, "camera.json"))
        ms = compare.MitsubaScene(scene, camera, size)
        if not os.path.exists(mask_path):
            interior, emitter = ms.surface_mask()
            np.savez(mask_path, interior=interior, emitter=emitter)
        depth = compare.MAX_DEPTH[args.mode]
        sampler = compare.REF_SAMPLER[args.mode]
        a, ta = ms.render(depth, args.spp, 1, sampler)
        b, tb = ms.render(depth, args.spp, 2, sampler)
        ref = 0.5 * (a + b)
        emitter = np.load(mask_path)["emitter"]
        noise = compare.whole_image_figures(a, b, emitter)
        mi.Bitmap(ref.astype(np.float32)).write(ref_path)
        with open(ref_path + ".json", "w") as f:
            json.dump({"spp": 2 * args.spp, "sampler": sampler, "seconds": ta + tb,
                       "halves_difference": noise}, f, indent=1)
        print(f"{ref_path}: 2 x {args.spp} spp in {ta + tb:.1f} s; halves differ by "
              f"{json.dumps(noise)} (the mean's noise is about half of that)")
        return 0
    ref = np.array(mi.Bitmap(ref_path), dtype=np.float64)[..., :3]
    masks = np.load(mask_path)
    windows = []
    for crop in crops:
        x0, y0, cw, ch = crop
        ref[y0:y0 + ch, x0:x0 + cw] = np.array(mi.Bitmap(crop_path(crop)),
                                               dtype=np.float64)[..., :3]
        with open(crop_path(crop) + ".json") as f:
            windows.append((crop, np.array(json.load(f)["block_rel_sem"])))
    for path in args.images:
        img = np.array(mi.Bitmap(path), dtype=np.float64)[..., :3]
        f = compare.whole_image_figures(img, ref, masks["emitter"], masks["interior"])
        print(f"{path}: rel RMS {100 * f['rel_rms']:.2f}%, blocks ({f['blocks']}) mean "
              f"{100 * f['block_mean']:.2f}% p95 {100 * f['block_p95']:.2f}% worst "
              f"{100 * f['block_worst']:.1f}% at block {f['worst_block']}, interior "
              f"({f['interior_blocks']}) mean {100 * f['interior_mean']:.2f}%")
        bt = compare.block_means(compare.luminance(img))
        br = compare.block_means(compare.luminance(ref))
        for (x0, y0, cw, ch), sem in windows:
            b = compare.BLOCK
            for i in range(ch // b):
                for j in range(cw // b):
                    r, c = y0 // b + i, x0 // b + j
                    print(f"  block [{r},{c}]: dmesh {bt[r, c]:.5g} reference {br[r, c]:.5g} "
                          f"rel diff {100 * (bt[r, c] - br[r, c]) / br[r, c]:+.2f}% "
                          f"(reference's standard error {100 * sem[i, j]:.2f}%)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
