#!/usr/bin/env python3
"""A stepmap render beside its path-traced reference, both shown alike: one exposure (the
reference's 99th-percentile luminance maps to 0.9, as in tools/chart's strips, then --ev more),
clamped, sRGB.
README's first picture is made with it from the default scene's reference
(tests/data/references/default):

    . scripts/env.sh
    build/tools/render/stepmap-render tests/data/references/default/default_scene.json \\
        --propagation fluence --res 64 --out out/default_fluence.exr
    .venv/bin/python tools/reference/side_by_side.py out/default_fluence.exr \\
        tests/data/references/default/exr/default_scene.exr --out docs/images/default_vs_reference.png --ev 1.5

usage: side_by_side.py STEPMAP.exr REFERENCE.exr --out PICTURE.png [--ev EV] [--gap PIXELS]
"""
import argparse
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "accuracy"))
import metrics  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("stepmap", help="the stepmap render (linear EXR)")
    ap.add_argument("reference", help="the path-traced reference (linear EXR, alpha = coverage)")
    ap.add_argument("--out", required=True, help="the picture (PNG)")
    ap.add_argument("--ev", type=float, default=0.0, help="exposure on top of the reference's display exposure, in EV (default 0)")
    ap.add_argument("--gap", type=int, default=4, help="black pixels between the two images (default 4)")
    args = ap.parse_args()
    ref = metrics.read_exr(args.reference)
    test = metrics.read_exr(args.stepmap)
    if ref.shape != test.shape:
        sys.exit(f"side_by_side: error: {args.stepmap} is {test.shape[1]}x{test.shape[0]}, "
                 f"{args.reference} {ref.shape[1]}x{ref.shape[0]}")
    exposure = metrics.display_exposure(ref) * 2.0 ** args.ev
    gap = np.zeros((ref.shape[0], max(args.gap, 0), 3))
    picture = np.concatenate([metrics.tonemap(test[..., :3], exposure), gap, metrics.tonemap(ref[..., :3], exposure)], axis=1)
    import matplotlib.pyplot as plt
    tmp = args.out + ".tmp.png"
    plt.imsave(tmp, np.clip(picture, 0.0, 1.0))
    os.replace(tmp, args.out)
    print(f"side_by_side: wrote {args.out} (exposure {exposure:.4g})")


if __name__ == "__main__":
    main()
