#!/usr/bin/env python3
"""Whole-image figures of dmesh images against a cached Mitsuba 3 reference.

    whole_image.py VENV_PYTHON reference SCENE MODE CACHE [--size WxH] [--spp N]
    whole_image.py VENV_PYTHON figures SCENE MODE CACHE IMAGE.exr... [--size WxH]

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
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(HERE)))
    args = ap.parse_args()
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
    for path in args.images:
        img = np.array(mi.Bitmap(path), dtype=np.float64)[..., :3]
        f = compare.whole_image_figures(img, ref, masks["emitter"], masks["interior"])
        print(f"{path}: rel RMS {100 * f['rel_rms']:.2f}%, blocks ({f['blocks']}) mean "
              f"{100 * f['block_mean']:.2f}% p95 {100 * f['block_p95']:.2f}% worst "
              f"{100 * f['block_worst']:.1f}% at block {f['worst_block']}, interior "
              f"({f['interior_blocks']}) mean {100 * f['interior_mean']:.2f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
