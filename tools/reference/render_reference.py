#!/usr/bin/env python3
"""Render a path-traced reference of a stepmap scene file with Mitsuba 3 (volpath).

The scene is first resolved by stepmap-render itself (--dump-scene): the world-space mesh it
voxelizes, the medium, the light and the camera, and for a heterogeneous medium the very density
samples the step map uses. So the reference sees exactly the stepmap scene, with:

- the medium inside the mesh: sigma_t = sigma_s + sigma_a (times the density), albedo
  sigma_s / sigma_t, isotropic phase (g = 0), through Mitsuba's `scale` so that sigma_t > 1 is fine;
- an index-matched (`null`) boundary; the paper's transmittance T (the share of light that enters)
  is modelled as irradiance multiplied by T on entry. Light leaves the medium unimpeded;
- the directional light: Mitsuba's `direction` is the way the light travels, as in stepmap;
  `irradiance` = light colour x intensity x T, perpendicular to the beam; point and spot lights
  (and several lights) become Mitsuba `point` / `spot` emitters of radiant intensity colour x
  intensity x T;
- the same perspective camera (vertical field of view, same aspect), black background.

Writes a linear RGBA EXR (half float) and a JSON sidecar with spp, time and a noise estimate
(the relative standard error of the mean over the object's pixels, from independent passes).

usage: render_reference.py SCENE.json --out REF.exr [--spp 4096] [--passes 8] [--variant scalar_rgb]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def fail(message):
    print(f"render_reference: error: {message}", file=sys.stderr)
    sys.exit(1)


def resolve_scene(scene_path, stepmap_render, folder):
    """Run stepmap-render --dump-scene; returns the parsed scene.json."""
    cmd = [stepmap_render, scene_path, "--dump-scene", folder, "--out", os.path.join(folder, "stepmap.exr")]
    env = dict(os.environ)
    if "XDG_RUNTIME_DIR" not in env:
        env["XDG_RUNTIME_DIR"] = tempfile.mkdtemp()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if r.returncode != 0:
        fail(f"{scene_path}: stepmap-render failed: {r.stderr.strip()}")
    with open(os.path.join(folder, "scene.json")) as f:
        return json.load(f)


def mitsuba_scene(mi, s, folder, spp, seed):
    T = mi.ScalarTransform4f
    sigma_s = np.array(s["sigma_s"], dtype=np.float64)
    sigma_a = np.array(s["sigma_a"], dtype=np.float64)
    sigma_t = sigma_s + sigma_a
    if np.any(sigma_t <= 0):
        fail("sigma_s + sigma_a must be > 0 for a reference")
    if s["g"] != 0:
        fail("only g = 0 is supported")
    albedo = (sigma_s / sigma_t).tolist()
    scale = float(sigma_t.max())
    medium = {"type": "homogeneous", "albedo": {"type": "rgb", "value": albedo},
              "sigma_t": {"type": "rgb", "value": (sigma_t / scale).tolist()}, "scale": scale,
              "phase": {"type": "isotropic"}}
    if s["density"] is not None:
        if not np.allclose(sigma_t, sigma_t[0]):
            fail("a heterogeneous reference needs a grey sigma_t")
        d = s["density"]
        data = np.load(os.path.join(folder, d["file"])).astype(np.float32)  # (z, y, x)
        dims = np.array(d["dims"], dtype=np.float64)
        lo, hi = np.array(d["box_min"]), np.array(d["box_max"])
        step = (hi - lo) / (dims - 1)
        # stepmap puts sample i at lo + i * step (corner aligned); Mitsuba's grid puts it at the
        # centre of cell i of its unit cube, so the cube spans [lo - step/2, hi + step/2].
        box_lo = lo - step / 2
        box_size = step * dims
        obj = np.array(s["object_to_world"], dtype=np.float64)
        to_world = T(obj.tolist()) @ T().translate(box_lo.tolist()) @ T().scale(box_size.tolist())
        medium = {"type": "heterogeneous", "albedo": {"type": "rgb", "value": albedo},
                  "sigma_t": {"type": "gridvolume", "grid": mi.VolumeGrid(data[..., None]),
                              "filter_type": "trilinear", "to_world": to_world},
                  "scale": scale, "phase": {"type": "isotropic"}}
    cam = s["camera"]
    w, h = s["image"]["width"], s["image"]["height"]
    scene = {
        "type": "scene",
        "integrator": {"type": "volpath", "max_depth": -1, "rr_depth": 64},
        "sensor": {"type": "perspective", "fov": cam["fov_y_degrees"], "fov_axis": "y",
                   "near_clip": 0.01, "far_clip": 100.0,
                   "to_world": T().look_at(origin=cam["position"], target=cam["target"], up=cam["up"]),
                   "film": {"type": "hdrfilm", "width": w, "height": h, "pixel_format": "rgba",
                            "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": spp, "seed": seed}},
        "object": {"type": "ply", "filename": os.path.join(folder, s["mesh"]), "face_normals": True,
                   "bsdf": {"type": "null"}, "interior": medium},
    }
    for i, emitter in enumerate(emitters(s, T)):
        scene[f"light{i}" if i else "light"] = emitter
    return scene


def emitters(s, T):
    """One Mitsuba emitter per stepmap light ("lights" of --dump-scene; older dumps: "light")."""
    out = []
    for light in s.get("lights", [dict(s["light"], type="directional")]):
        value = (np.array(light["colour"]) * light["intensity"] * s["transmittance"]).tolist()
        kind = light.get("type", "directional")
        if kind == "directional":
            out.append({"type": "directional", "direction": light["direction"], "irradiance": {"type": "rgb", "value": value}})
            continue
        # Point and spot: `intensity` is the radiant intensity, as in stepmap (irradiance I / d^2).
        emitter = {"type": "point" if kind == "point" else "spot", "intensity": {"type": "rgb", "value": value}}
        if kind == "point":
            emitter["position"] = light["position"]
        else:
            # Mitsuba's spot falls off smoothly from beam_width to cutoff_angle; stepmap's cone is a
            # smoothstep over the same angles (near, not identical, in between).
            p = np.array(light["position"], dtype=float)
            d = np.array(light["direction"], dtype=float)
            up = [0.0, 1.0, 0.0] if abs(d[1]) < 0.9 * np.linalg.norm(d) else [1.0, 0.0, 0.0]
            emitter["to_world"] = T().look_at(origin=p.tolist(), target=(p + d).tolist(), up=up)
            emitter["cutoff_angle"] = light["angle_degrees"]
            emitter["beam_width"] = max(light["angle_degrees"] - light["soft_degrees"], 1e-3)
        out.append(emitter)
    return out


def save_exr(mi, path, rgba):
    bitmap = mi.Bitmap(rgba.astype(np.float32), mi.Bitmap.PixelFormat.RGBA)
    bitmap = bitmap.convert(component_format=mi.Struct.Type.Float16)
    tmp = path + ".tmp.exr"
    bitmap.write(tmp)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--out", required=True, help="output .exr")
    ap.add_argument("--spp", type=int, default=4096, help="samples per pixel in all (default 4096)")
    ap.add_argument("--passes", type=int, default=8, help="independent passes the spp are split into, "
                    "for the noise estimate (default 8)")
    ap.add_argument("--variant", default="scalar_rgb")
    ap.add_argument("--stepmap-render", default=os.path.join(ROOT, "build/tools/render/stepmap-render"))
    a = ap.parse_args()
    if not a.out.endswith(".exr"):
        fail(f"{a.out}: the output must be .exr")
    if a.spp < a.passes or a.passes < 2:
        fail("need --passes >= 2 and --spp >= --passes")
    import mitsuba as mi
    mi.set_variant(a.variant)
    with tempfile.TemporaryDirectory() as folder:
        s = resolve_scene(a.scene, a.stepmap_render, folder)
        per_pass = a.spp // a.passes
        images = []
        t0 = time.time()
        for p in range(a.passes):
            scene = mi.load_dict(mitsuba_scene(mi, s, folder, per_pass, seed=p))
            images.append(np.array(mi.render(scene, spp=per_pass, seed=p)))
        seconds = time.time() - t0
    stack = np.stack(images)                      # (passes, h, w, 4)
    mean = stack.mean(axis=0)
    mask = mean[..., 3] > 0.5
    lum = stack[..., :3].mean(axis=-1)            # (passes, h, w)
    # Standard error of each pixel's mean from the spread of the passes, relative to the
    # object's mean radiance; and the median per-pixel relative error.
    sem = lum.std(axis=0, ddof=1) / np.sqrt(a.passes)
    m = lum.mean(axis=0)
    obj_mean = float(m[mask].mean()) if mask.any() else 0.0
    rel_pixel = sem[mask] / np.maximum(m[mask], 1e-6) if mask.any() else np.zeros(1)
    save_exr(mi, a.out, mean)
    meta = {
        "scene": os.path.basename(a.scene), "spp": per_pass * a.passes, "passes": a.passes,
        "variant": a.variant, "mitsuba": mi.__version__, "seconds": round(seconds, 1),
        "threads": os.cpu_count(), "object_pixels": int(mask.sum()),
        "mean_radiance": obj_mean,
        "noise_rel_rms_of_mean": float(np.sqrt((sem[mask] ** 2).mean()) / obj_mean) if obj_mean > 0 else None,
        "noise_rel_median_pixel": float(np.median(rel_pixel)),
        "integrator": "volpath max_depth=-1 rr_depth=64, null boundary, irradiance x transmittance",
    }
    tmp = a.out[:-4] + ".json.tmp"
    with open(tmp, "w") as f:
        json.dump(meta, f, indent=2)
        f.write("\n")
    os.replace(tmp, a.out[:-4] + ".json")
    print(json.dumps(meta))


if __name__ == "__main__":
    main()
