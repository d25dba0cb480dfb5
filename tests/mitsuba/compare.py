#!/usr/bin/env python3
"""Cross-check of dmesh's images against Mitsuba 3 on one scene.

    compare.py VENV_PYTHON DMESH SCENE WORK [--source DIR] [--size WxH]
               [--modes direct,interreflection] [--json PATH]

VENV_PYTHON is the Python of the virtual environment made by setup_venv.sh (the
script re-executes itself with it when started by another interpreter), DMESH
the dmesh binary, SCENE a folder name under scenes/ (scenes/SCENE/SCENE.obj and
its camera.json), WORK a folder for the outputs (created if missing).

For each mode, direct (dmesh --bounces 0, Mitsuba path max_depth 2) and
interreflection (dmesh's default bounces, Mitsuba max_depth -1):

1. runs ``dmesh run scenes/SCENE/SCENE.obj -o WORK/dmesh-b0|dmesh-bdefault
   --size WxH -q`` in the source folder and reads ``shaded.exr`` (linear
   radiance) with ``mi.Bitmap`` and ``seconds_total`` from ``report.json``;
2. renders Mitsuba twice at N spp with different seeds (direct: ``ldsampler``, a
   randomised low-discrepancy sampler, N a power of 4; interreflection: the
   ``multijitter`` sampler, see REF_SAMPLER); the mean relative
   difference of the two over the kept blocks is Mitsuba's own noise, and must
   be below a quarter of the mode's threshold (N is raised until it is); the
   reference is the mean of the two renders (2N spp);
3. compares over 8x8-pixel blocks: per block |mean_dmesh - mean_mitsuba| /
   mean_mitsuba of the luminance (Rec. 709), keeping only blocks interior to one
   surface (from an ``aov`` render: every pixel sees the same plane, i.e. equal
   unit geometric normal and equal offset n.p, and the same albedo; partly
   covered pixels average to a different value and reject their block), that
   see no emitter (a nested ``path`` max_depth 1 channel is zero), and whose
   Mitsuba mean is at least 1% of the 99th percentile of the image's
   non-emitter pixels;
4. renders Mitsuba at 1, 2, 4, ... spp with its default ``independent``
   sampler, and at 4, 16, 64, ... spp with the ``ldsampler`` (fresh seeds, at
   most half the reference's spp) until its block difference against the
   reference falls below dmesh's mean difference: that spp and its seconds are
   Mitsuba's time to dmesh's accuracy.

Prints one line per mode, writes WORK/SCENE-crosscheck.json (or --json) and
exits 0 when the mean relative difference is below 1% (direct) and 3%
(interreflection) and Mitsuba's noise is below a quarter of that; 1 otherwise;
2 for a bad command line or a failed dmesh run.
"""

import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))

#: Thresholds on the mean relative block difference, per mode.
THRESHOLDS = {"direct": 0.01, "interreflection": 0.03}
#: Thresholds on the whole-image figures (whole_image_figures), per mode (relative RMS over
#: the non-emitter pixels, and over the 8x8 blocks without emitter pixels, silhouettes, creases
#: and contacts included, the mean, the 95th percentile and the worst block). Direct light: the
#: targets of the default `dmesh run`. Interreflection: the targets, a mean of 0.5%, a 95th
#: percentile of 1.5% and a worst block of 8%. At 128x128 the cube gives 0.25% / 0.47% / 0.7%
#: and the Cornell box 0.38% / 0.96% / 2.8% against the multi-jittered reference (REF_SAMPLER;
#: against the ldsampler's it was 0.52% / 2.04% / 4.1%, see docs/validation.md).
WHOLE_THRESHOLDS = {"direct": {"rel_rms": 0.01, "block_worst": 0.05},
                    "interreflection": {"block_mean": 0.005, "block_p95": 0.015,
                                        "block_worst": 0.08}}
#: Mitsuba path max_depth per mode (2: emitted + direct light; -1: unlimited).
MAX_DEPTH = {"direct": 2, "interreflection": -1}
#: Mitsuba sampler of the reference renders, per mode. The ldsampler (randomised
#: low-discrepancy) has far less noise at equal spp, and with direct light it agrees with
#: dmesh's exact light to 0.05% per block. With interreflection its error is not noise: it does
#: not average out between seeds. On the Cornell box at 256x256 (2 x 1024 spp) its mean is 1.9%
#: above independent and multi-jittered renders over the short block's front face (those two
#: agree to 0.1% on every wall), while its own two seeds agree to 0.36% per block, so the
#: halves' check cannot see it. Interreflection uses ``multijitter`` (Kensler's correlated
#: multi-jittered samples, a fresh pattern per pixel): unbiased, and about half the variance of
#: independent samples at equal spp.
REF_SAMPLER = {"direct": "ldsampler", "interreflection": "multijitter"}
#: Starting spp of each of the two reference renders (powers of 4 for Mitsuba's
#: ldsampler; measured to pass the noise check with a margin on the shipped scenes
#: at 128x128, and raised automatically when it fails).
START_SPP = {"direct": 256, "interreflection": 1024}
MAX_SPP = 16384
BLOCK = 8
AOV_SPP = 64
#: Smallest number of kept blocks for a meaningful comparison.
MIN_BLOCKS = 20


def reexec_in_venv(python):
    """Runs this script with the venv's interpreter unless it already is the one running."""
    venv = os.path.dirname(os.path.dirname(os.path.abspath(python)))
    if os.path.realpath(sys.prefix) == os.path.realpath(venv):
        return
    if os.environ.get("DMESH_MITSUBA_REEXEC"):
        sys.exit(f"compare.py: {python} does not run in its virtual environment {venv}")
    env = dict(os.environ, DMESH_MITSUBA_REEXEC="1")
    os.execve(python, [python, os.path.abspath(__file__)] + sys.argv[1:], env)


def luminance(img):
    return 0.2126 * img[..., 0] + 0.7152 * img[..., 1] + 0.0722 * img[..., 2]


def blocks(a, b=BLOCK):
    """(H/b, W/b, b*b, ...) view of an (H, W, ...) array (cropped to multiples of b)."""
    h, w = a.shape[0] // b * b, a.shape[1] // b * b
    a = a[:h, :w]
    s = a.reshape(h // b, b, w // b, b, *a.shape[2:]).swapaxes(1, 2)
    return s.reshape(h // b, w // b, b * b, *a.shape[2:])


def block_means(lum):
    return blocks(lum).mean(axis=2)


def rel_diff(test, ref, keep):
    """Per kept block |test - ref| / ref of the block means of luminance."""
    t, r = block_means(luminance(test))[keep], block_means(luminance(ref))[keep]
    return np.abs(t - r) / r


def whole_image_figures(test, ref, emitter_pixels, interior=None):
    """Figures over the whole image, silhouettes, creases and contacts included.

    rel_rms: RMS of the luminance difference over all non-emitter pixels divided by the RMS
    of the reference's luminance there. Blocks: every 8x8 block with no emitter pixel whose
    reference mean is at least 1% of the 99th percentile of the non-emitter pixels (the floor
    of the interior blocks), per block |mean_test - mean_ref| / mean_ref: their mean, 95th
    percentile and worst (with its block row and column). With `interior` (compare.py's
    interior blocks), also the mean over the interior blocks that pass the same floor."""
    lt, lr = luminance(test), luminance(ref)
    lit = ~emitter_pixels
    rel_rms = float(np.sqrt(((lt - lr)[lit] ** 2).mean() / (lr[lit] ** 2).mean()))
    p99 = float(np.percentile(lr[lit], 99))
    bt, br = block_means(lt), block_means(lr)
    keep = ~blocks(emitter_pixels).any(axis=2) & (br >= 0.01 * p99)
    d = np.abs(bt - br)[keep] / br[keep]
    rows, cols = np.nonzero(keep)
    w = int(np.argmax(d))
    out = {"rel_rms": rel_rms, "blocks": int(keep.sum()), "block_mean": float(d.mean()),
           "block_p95": float(np.percentile(d, 95)), "block_worst": float(d.max()),
           "worst_block": [int(rows[w]), int(cols[w])]}
    if interior is not None:
        ki = interior & (br >= 0.01 * p99)
        out["interior_blocks"] = int(ki.sum())
        out["interior_mean"] = float((np.abs(bt - br)[ki] / br[ki]).mean())
    return out


class MitsubaScene:
    def __init__(self, scene, camera, size, crop=None):
        self.scene, self.camera, self.size, self.crop = scene, camera, size, crop
        self.loaded = {}

    def get(self, max_depth, sampler):
        key = (max_depth, sampler)
        if key not in self.loaded:
            self.loaded[key] = mi.load_dict(export_mitsuba.scene_dict(
                mi, self.scene, self.camera, max_depth, self.size, sampler=sampler,
                crop=self.crop))
        return self.loaded[key]

    def render(self, max_depth, spp, seed, sampler="ldsampler"):
        """Linear RGB image (H, W, 3) and the seconds mi.render took."""
        s = self.get(max_depth, sampler)
        t0 = time.perf_counter()
        img = np.array(mi.render(s, spp=spp, seed=seed), dtype=np.float64)
        return img, time.perf_counter() - t0

    def surface_mask(self):
        """Blocks interior to one plane with one albedo and no emitter, and the emitter pixels."""
        integ = {"type": "aov", "aovs": "p:position,n:geo_normal,a:albedo",
                 "e": {"type": "path", "max_depth": 1, "hide_emitters": False}}
        s = mi.load_dict(export_mitsuba.scene_dict(mi, self.scene, self.camera,
                                                   size=self.size, integrator=integ))
        aov = np.array(mi.render(s, spp=AOV_SPP, seed=7), dtype=np.float64)
        if aov.shape[-1] != 12:
            raise RuntimeError(f"unexpected aov channels: {aov.shape[-1]} (want e, p, n, a: 12)")
        emit, p, n, alb = aov[..., 0:3], aov[..., 3:6], aov[..., 6:9], aov[..., 9:12]
        verts = np.array(self.scene["vertices"])
        diag = np.linalg.norm(verts.max(axis=0) - verts.min(axis=0))
        offset = (n * p).sum(axis=-1)
        nb, ob, ab, eb = blocks(n), blocks(offset), blocks(alb), blocks(emit)
        n0 = nb[:, :, :1, :]
        unit = np.abs(np.linalg.norm(nb, axis=-1) - 1) < 1e-4
        same_n = (nb * n0).sum(axis=-1) > 1 - 1e-4
        same_plane = np.abs(ob - ob[:, :, :1]) < 1e-4 * diag
        same_albedo = np.abs(ab - ab[:, :, :1, :]).max(axis=-1) < 1e-4
        no_emitter = eb.max(axis=(2, 3)) == 0
        interior = (unit & same_n & same_plane & same_albedo).all(axis=2) & no_emitter
        emitter_pixels = emit.max(axis=-1) > 0
        #: mean world position of each block (for the report of the worst blocks)
        self.block_position = blocks(p).mean(axis=2)
        return interior, emitter_pixels


def run_dmesh(dmesh, source, scene_name, out, size, bounces):
    cmd = [dmesh, "run", f"scenes/{scene_name}/{scene_name}.obj", "-o", out,
           "--size", f"{size[0]}x{size[1]}", "-q"]
    if bounces is not None:
        cmd += ["--bounces", str(bounces)]
    r = subprocess.run(cmd, cwd=source, capture_output=True, text=True)
    if r.returncode != 0:
        print(f"compare.py: {' '.join(cmd)} failed ({r.returncode}):\n{r.stderr}", file=sys.stderr)
        sys.exit(2)
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    img = np.array(mi.Bitmap(os.path.join(out, "shaded.exr")), dtype=np.float64)[..., :3]
    return img, report


def compare_mode(ms, mode, dmesh_img, report, interior, emitter_pixels, log):
    thr = THRESHOLDS[mode]
    depth = MAX_DEPTH[mode]
    spp = START_SPP[mode]
    seed = 1
    while True:
        a, ta = ms.render(depth, spp, seed, REF_SAMPLER[mode])
        b, tb = ms.render(depth, spp, seed + 1, REF_SAMPLER[mode])
        ref = 0.5 * (a + b)
        lum = luminance(ref)
        p99 = float(np.percentile(lum[~emitter_pixels], 99))
        keep = interior & (block_means(lum) >= 0.01 * p99)
        noise = float(rel_diff(a, b, keep).mean()) if keep.any() else float("nan")
        log(f"  {mode}: Mitsuba 2 x {spp} spp, {ta + tb:.1f} s, noise {100 * noise:.3f}% "
            f"(limit {100 * thr / 4:.3f}%)")
        if not keep.any() or noise < thr / 4 or spp >= MAX_SPP:
            break
        # Noise falls as 1/sqrt(spp): aim 30% below the limit (the ldsampler takes
        # powers of 4 only).
        factor = (noise / (0.7 * thr / 4)) ** 2
        if REF_SAMPLER[mode] == "ldsampler":
            spp = min(MAX_SPP, int(4 ** np.ceil(np.log(spp * factor) / np.log(4))))
        else:
            spp = min(MAX_SPP, int(np.ceil(spp * factor)))
        seed += 2
    d = rel_diff(dmesh_img, ref, keep)
    mean_d = float(d.mean())
    p95 = float(np.percentile(d, 95))

    # Mitsuba's spp and time to reach dmesh's mean difference from its own reference:
    # with its default independent sampler at 1, 2, 4, ... spp and with the
    # ldsampler at 4, 16, 64, ... spp (fresh seeds; at most half the reference's spp).
    ladders = {}
    for sampler, step, first in (("independent", 2, 1), ("ldsampler", 4, 4)):
        steps, reached, k = [], None, first
        while k <= spp:
            img, t = ms.render(depth, k, 1000 + k, sampler)
            e = float(rel_diff(img, ref, keep).mean())
            steps.append({"spp": k, "seconds": t, "mean_rel_diff": e})
            if e < mean_d:
                reached = steps[-1]
                break
            k *= step
        ladders[sampler] = {"reached": reached, "steps": steps}

    # The worst kept blocks, for a look at where the two disagree.
    rows, cols = np.nonzero(keep)
    order = np.argsort(-d)[:5]
    worst = [{"block_row": int(rows[i]), "block_col": int(cols[i]), "rel_diff": float(d[i]),
              "position": [round(float(c), 4) for c in ms.block_position[rows[i], cols[i]]],
              "dmesh": float(block_means(luminance(dmesh_img))[rows[i], cols[i]]),
              "mitsuba": float(block_means(lum)[rows[i], cols[i]])} for i in order]
    signed = (block_means(luminance(dmesh_img))[keep] - block_means(lum)[keep]) / \
        block_means(lum)[keep]
    whole = whole_image_figures(dmesh_img, ref, emitter_pixels, interior)
    whole_passed = {k: bool(whole[k] <= v) for k, v in WHOLE_THRESHOLDS[mode].items()}
    return {
        "mode": mode,
        "threshold": thr,
        "blocks_total": int(keep.size),
        "blocks_kept": int(keep.sum()),
        "mean_rel_diff": mean_d,
        "p95_rel_diff": p95,
        "mean_signed_rel_diff": float(signed.mean()),
        "max_rel_diff": float(d.max()),
        "dmesh_seconds": float(report["seconds_total"]),
        "dmesh_bounces": report.get("solve", {}).get("bounces"),
        "dmesh_iterations": report.get("solve", {}).get("iterations"),
        "mitsuba_max_depth": depth,
        "mitsuba_spp": 2 * spp,
        "mitsuba_seconds": ta + tb,
        "mitsuba_noise": noise,
        "noise_ok": bool(noise < thr / 4),
        "mitsuba_to_dmesh_accuracy": ladders,
        "worst_blocks": worst,
        "whole_image": whole,
        "whole_image_thresholds": WHOLE_THRESHOLDS[mode],
        "whole_image_passed": whole_passed,
        "passed": bool(mean_d < thr and noise < thr / 4 and keep.sum() >= MIN_BLOCKS and
                       all(whole_passed.values())),
        "images": {"mitsuba_a": a, "mitsuba_b": b, "reference": ref},
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("python", help="the virtual environment's python")
    ap.add_argument("dmesh", help="the dmesh binary")
    ap.add_argument("scene", help="scene name under scenes/")
    ap.add_argument("work", help="output folder")
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(HERE)),
                    help="project root (default: two levels above this script)")
    ap.add_argument("--size", default="128x128")
    ap.add_argument("--modes", default="direct,interreflection")
    ap.add_argument("--json", help="output JSON (default WORK/SCENE-crosscheck.json)")
    ap.add_argument("--save-images", action="store_true",
                    help="also write the Mitsuba reference EXRs into WORK")
    args = ap.parse_args()
    reexec_in_venv(args.python)

    global mi, np, export_mitsuba
    import numpy as np
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    sys.path.insert(0, HERE)
    sys.dont_write_bytecode = True  # no __pycache__ in the source tree
    import export_mitsuba

    try:
        size = tuple(int(s) for s in args.size.lower().split("x"))
        assert len(size) == 2 and min(size) >= BLOCK
    except (ValueError, AssertionError):
        ap.error(f"--size must be WxH with both at least {BLOCK}, got {args.size}")
    modes = args.modes.split(",")
    for m in modes:
        if m not in THRESHOLDS:
            ap.error(f"unknown mode {m} (direct, interreflection)")
    dmesh = os.path.abspath(args.dmesh)
    source = os.path.abspath(args.source)
    work = os.path.abspath(args.work)
    os.makedirs(work, exist_ok=True)
    scene_path = os.path.join(source, "scenes", args.scene, f"{args.scene}.obj")
    if not os.path.exists(scene_path):
        ap.error(f"no scene {scene_path}")

    def log(msg):
        print(msg, flush=True)

    sidedness = export_mitsuba.check_one_sidedness(mi)
    scene = export_mitsuba.load_obj(scene_path)
    camera = export_mitsuba.load_camera(os.path.join(source, "scenes", args.scene, "camera.json"))
    ms = MitsubaScene(scene, camera, size)
    interior, emitter_pixels = ms.surface_mask()

    results = []
    for mode in modes:
        bounces = 0 if mode == "direct" else None
        out = os.path.join(work, "dmesh-b0" if mode == "direct" else "dmesh-bdefault")
        dmesh_img, report = run_dmesh(dmesh, source, args.scene, out, size, bounces)
        if dmesh_img.shape[:2] != (size[1], size[0]):
            print(f"compare.py: {out}/shaded.exr is {dmesh_img.shape[1]}x{dmesh_img.shape[0]}, "
                  f"expected {size[0]}x{size[1]}", file=sys.stderr)
            return 2
        r = compare_mode(ms, mode, dmesh_img, report, interior, emitter_pixels, log)
        images = r.pop("images")
        if args.save_images:
            mi.Bitmap(images["reference"].astype(np.float32)).write(
                os.path.join(work, f"mitsuba-{mode}.exr"))
        r["scene"] = args.scene
        results.append(r)
        reach_s = []
        for sampler, lad in r["mitsuba_to_dmesh_accuracy"].items():
            reach = lad["reached"]
            reach_s.append(f"{sampler} {reach['spp']} spp {reach['seconds']:.2f} s" if reach
                           else f"{sampler} not reached by {lad['steps'][-1]['spp']} spp")
        reach_s = ", ".join(reach_s)
        log(f"{args.scene} {mode}: blocks {r['blocks_kept']}/{r['blocks_total']}, "
            f"mean rel diff {100 * r['mean_rel_diff']:.3f}% "
            f"(signed {100 * r['mean_signed_rel_diff']:+.3f}%), "
            f"p95 {100 * r['p95_rel_diff']:.3f}%, threshold {100 * r['threshold']:.0f}%; "
            f"dmesh {r['dmesh_seconds']:.2f} s; Mitsuba {r['mitsuba_spp']} spp "
            f"{r['mitsuba_seconds']:.1f} s (noise {100 * r['mitsuba_noise']:.3f}%); "
            f"Mitsuba to dmesh's accuracy: {reach_s}; "
            f"whole image: rel RMS {100 * r['whole_image']['rel_rms']:.2f}%, blocks mean "
            f"{100 * r['whole_image']['block_mean']:.2f}% p95 "
            f"{100 * r['whole_image']['block_p95']:.2f}% worst "
            f"{100 * r['whole_image']['block_worst']:.1f}% (limits "
            f"{', '.join(f'{k} {100 * v:g}%' for k, v in r['whole_image_thresholds'].items())}); "
            f"{'PASS' if r['passed'] else 'FAIL'}")

    out_json = args.json or os.path.join(work, f"{args.scene}-crosscheck.json")
    with open(out_json, "w") as f:
        json.dump({"scene": args.scene, "size": list(size), "block": BLOCK,
                   "mitsuba_version": mi.__version__, "numpy_version": np.__version__,
                   "variant": mi.variant(), "light_offset_rel": export_mitsuba.LIGHT_OFFSET,
                   "one_sidedness": sidedness, "results": results}, f, indent=1)
    return 0 if all(r["passed"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
