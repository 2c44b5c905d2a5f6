#!/usr/bin/env python3
"""Fit the radiance scale of each fitted calibration (paper_scaled, diffusion) once, on a fixed
training subset of the references, and write it where the engine and the tests read it:

- engine/core/calibration_fit.h (kPaperScaledRadianceScale, kDiffusionRadianceScale);
- tests/data/references/calibration.json (training scenes, resolutions, objective, the fitted
  scales and the training error), which tests/calibration_test.cpp checks against the header.

Methods of tools/accuracy/methods.json marked "fitted_scale": true (a propagation variant, such
as several step maps or soft-min, with a calibration's step cost) get a scale of their own, fitted
by the same objective on the same scenes and N. It goes to calibration.json's "variants" (with the
method's scene overrides, so a later change to them is noticed), not into the engine: accuracy.py
passes it to the renderer as the scene's material.radiance_scale.

The scale K multiplies the displayed radiance linearly (reference scenes have no specular term),
so every training scene is rendered once per N (with the compiled scale, then divided by it) and
K is searched for directly: the K that minimises the mean FLIP (the chart's headline metric)
over every training scene and N, by golden-section search over log10 K. (The relMSE-optimal K
has a closed form, sum(s r / (r^2 + eps)) / sum(s^2 / (r^2 + eps)); it is recorded too, but it
lets the darkest pixels decide and leaves the images far too dark.)
Rebuild after running it (the scale is compiled in), then rerun tools/accuracy.

usage: fit_calibration.py [--training bunny_45,dragon_back] [--res 16,32,64,128] [--methods a,b]
  --methods fits only those (compiled or variant) and keeps the other recorded scales; it needs the
  recorded training scenes and N.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import accuracy  # noqa: E402
import metrics  # noqa: E402

TRAINING = ["bunny_45", "dragon_back"]
FITTED = ["paper_scaled", "diffusion"]


def compiled_scale(render_exe, scene_path, folder):
    out = os.path.join(folder, "dump")
    subprocess.run([render_exe, scene_path, "--dump-scene", out, "--res", "4", "--out", os.path.join(folder, "x.exr")],
                   check=True, capture_output=True)
    with open(os.path.join(out, "scene.json")) as f:
        return float(json.load(f)["radiance_scale"])


def main():
    ap = argparse.ArgumentParser(description="fit the calibrations' radiance scales on the training references")
    ap.add_argument("--training", default=",".join(TRAINING))
    ap.add_argument("--res", default="16,32,64,128")
    ap.add_argument("--build", default=os.path.join(accuracy.ROOT, "build"))
    ap.add_argument("--methods", help="comma list: fit only these (default: paper_scaled, diffusion and every "
                                      "\"fitted_scale\" method of methods.json)")
    a = ap.parse_args()
    training = a.training.split(",")
    resolutions = [int(x) for x in a.res.split(",")]
    render_exe = os.path.join(a.build, "tools", "render", "stepmap-render")
    os.environ.setdefault("XDG_RUNTIME_DIR", tempfile.mkdtemp())
    all_methods = accuracy.load_methods(os.path.join(accuracy.ROOT, "tools", "accuracy", "methods.json"), None)
    variants = [m["name"] for m in all_methods if m.get("fitted_scale")]
    methods = {m["name"]: m for m in all_methods}
    wanted = a.methods.split(",") if a.methods else FITTED + variants
    for w in wanted:
        if w not in FITTED + variants:
            accuracy.fail(f"--methods: \"{w}\" is neither a compiled calibration ({', '.join(FITTED)}) nor a "
                          f"\"fitted_scale\" method of methods.json ({', '.join(variants) or 'none'})")
    accuracy.reference_scenes(training)  # checks they exist
    record = {"training": training, "resolutions": resolutions,
              "objective": "mean FLIP over the training scenes and resolutions (golden-section search over log10 K)",
              "calibrations": {}, "variants": {}}
    ref_json = os.path.join(accuracy.REFS, "calibration.json")
    if a.methods:
        old = accuracy.load_json(ref_json, "calibration record")
        if old.get("training") != training or old.get("resolutions") != resolutions:
            accuracy.fail(f"--methods: {ref_json} was fitted on {old.get('training')} at N = {old.get('resolutions')}; "
                          "fit only some methods on the same scenes and N, or fit them all")
        record["calibrations"] = old.get("calibrations", {})
        record["variants"] = {k: v for k, v in old.get("variants", {}).items() if k in variants}
    with tempfile.TemporaryDirectory() as tmp:
        for name in wanted:
            num = den = 0.0
            renders = []
            k0 = None
            for scene in training:
                ref = metrics.read_exr(os.path.join(accuracy.REFS, "exr", scene + ".exr"))
                mask = metrics.object_mask(ref)
                r = ref[..., :3][mask].astype(np.float64)
                eps = (metrics.REL_EPS * r.mean()) ** 2
                path = accuracy.method_scene(scene, methods[name], tmp, use_fit=False)
                if k0 is None:
                    k0 = compiled_scale(render_exe, path, tmp)
                for n in resolutions:
                    out = os.path.join(tmp, f"{scene}_{name}_{n}.exr")
                    accuracy.run([render_exe, path, "--res", str(n), "--out", out] + methods[name].get("render_args", []))
                    s = metrics.read_exr(out)[..., :3][mask].astype(np.float64) / k0
                    num += float((s * r / (r * r + eps)).sum())
                    den += float((s * s / (r * r + eps)).sum())
                    full = metrics.read_exr(out)[..., :3] / k0
                    renders.append((s, r, eps, ref, full))
            k_relmse = num / den

            def mean_flip(k):
                return float(np.mean([metrics.flip_map(ref, k * full)[metrics.object_mask(ref)].mean()
                                      for _, _, _, ref, full in renders]))

            lo, hi = -3.0, 0.5  # log10 K
            g = (np.sqrt(5.0) - 1.0) / 2.0
            x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
            f1, f2 = mean_flip(10 ** x1), mean_flip(10 ** x2)
            while hi - lo > 0.02:
                if f1 < f2:
                    hi, x2, f2 = x2, x1, f1
                    x1 = hi - g * (hi - lo)
                    f1 = mean_flip(10 ** x1)
                else:
                    lo, x1, f1 = x1, x2, f2
                    x2 = lo + g * (hi - lo)
                    f2 = mean_flip(10 ** x2)
            k = float(f"{10 ** ((lo + hi) / 2):.6g}")
            rel = float(np.mean([((k * s - r) ** 2 / (r * r + eps)).mean() for s, r, eps, _, _ in renders]))
            fit = {"radiance_scale": k, "training_mean_flip": mean_flip(k),
                   "training_rel_mse": rel, "rel_mse_optimal_scale": float(f"{k_relmse:.6g}")}
            if name in FITTED:
                record["calibrations"][name] = fit
            else:
                record["variants"][name] = {"scene": methods[name].get("scene", {}), **fit}
            print(f"fit_calibration: {name}: radiance scale {k:.6g} (training mean FLIP {fit['training_mean_flip']:.4f}, "
                  f"relMSE {rel:.4g}; the relMSE-optimal scale would be {k_relmse:.4g})", file=sys.stderr)
    if not record["variants"]:
        del record["variants"]
    with open(ref_json + ".tmp", "w") as f:
        json.dump(record, f, indent=2)
        f.write("\n")
    os.replace(ref_json + ".tmp", ref_json)
    c = record["calibrations"]
    header = os.path.join(accuracy.ROOT, "engine", "core", "calibration_fit.h")
    text = ("// Written by tools/accuracy/fit_calibration.py; do not edit by hand. The fit and its training\n"
            "// scenes are recorded in tests/data/references/calibration.json (a test checks the two agree).\n"
            "#pragma once\n\nnamespace stepmap {\n\n"
            f"inline constexpr float kPaperScaledRadianceScale = {c['paper_scaled']['radiance_scale']:.6g}f;\n"
            f"inline constexpr float kDiffusionRadianceScale = {c['diffusion']['radiance_scale']:.6g}f;\n\n"
            "} // namespace stepmap\n")
    with open(header) as f:
        same = f.read() == text
    if same:  # only variants fitted, or the same scales again: leave the header (and the build) alone
        print(f"fit_calibration: wrote {ref_json} ({header} unchanged); rerun tools/accuracy", file=sys.stderr)
        return
    with open(header + ".tmp", "w") as f:
        f.write(text)
    os.replace(header + ".tmp", header)
    print(f"fit_calibration: wrote {ref_json} and {header}; rebuild, then rerun tools/accuracy", file=sys.stderr)


if __name__ == "__main__":
    main()
