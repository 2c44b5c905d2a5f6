#!/usr/bin/env python3
"""tools/chart: the speed-accuracy chart and the comparison strips from tools/accuracy's table.

- accuracy_chart.png / .svg: error (mean FLIP, and relMSE) against frame time, one curve per
  method, one point per N (labelled), averaged over the reference scenes; the Pareto front over
  every (method, N) point (nothing else is both faster and more accurate) is marked.
- accuracy_scenes.png / .svg: the same, mean FLIP only, one small panel per scene.
- strips/NAME.png: like the paper's Figures 6-7: the reference, then stepmap at several N, then
  the FLIP error map, one row per method. All images of a strip share one exposure (the
  reference's 99th percentile maps to 0.9), so an image brighter than the reference looks it;
  FLIP scores the images exactly as shown.

usage: chart.py [--results docs/accuracy/results.json] [--renders out/accuracy] [--out docs/images/accuracy]
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "accuracy"))
import metrics  # noqa: E402

STRIP_RES = [16, 32, 64, 128]
plt.rcParams.update({"svg.hashsalt": "stepmap", "font.size": 9})  # reproducible SVG ids


def style(i):
    """Method i's colour and marker: matplotlib's ten default colours with circles, then (from the
    eleventh method on, the baselines) other colours with squares, so no two curves look alike."""
    if i < 10:
        return f"C{i}", "o"
    extra = ["#000000", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"]
    return extra[(i - 10) % len(extra)], "s"


def pareto(points):
    """Indices of the points (x = ms, y = error) that no other point beats in both."""
    keep = []
    for i, (x, y) in enumerate(points):
        if not any((x2 <= x and y2 <= y) and (x2 < x or y2 < y) for j, (x2, y2) in enumerate(points) if j != i):
            keep.append(i)
    return sorted(keep, key=lambda i: points[i][0])


def aggregate(rows, method, metric, scenes):
    by_n = {}
    for r in rows:
        if r["method"] == method and r["scene"] in scenes and r.get("frame_ms") is not None:
            by_n.setdefault(r["res"], []).append(r)
    out = []
    for n in sorted(by_n):
        rs = by_n[n]
        if len(rs) != len(scenes):
            continue
        out.append((n, float(np.mean([r["frame_ms"] for r in rs])), float(np.mean([r[metric] for r in rs]))))
    return out


def error_chart(doc, scenes, path_base, title):
    rows, methods = doc["rows"], doc["methods"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    for ax, metric, label in ((axes[0], "mean_flip", "mean FLIP (lower is better)"),
                              (axes[1], "rel_mse", "relMSE (lower is better)")):
        allpts = []
        for i, m in enumerate(methods):
            pts = aggregate(rows, m["name"], metric, scenes)
            if not pts:
                continue
            xs, ys = [p[1] for p in pts], [p[2] for p in pts]
            colour, marker = style(i)
            ax.plot(xs, ys, marker + "-", color=colour, label=m["label"], ms=4)
            for n, x, y in pts:
                ax.annotate(str(n), (x, y), textcoords="offset points", xytext=(3, 3), fontsize=7, color=colour)
            allpts += [(x, y) for _, x, y in pts]
        if allpts:
            front = [allpts[i] for i in pareto(allpts)]
            ax.plot([p[0] for p in front], [p[1] for p in front], "--", color="0.3", lw=1, zorder=0,
                    label="Pareto front")
            ax.scatter([p[0] for p in front], [p[1] for p in front], s=90, facecolors="none", edgecolors="0.3")
        ax.set_xscale("log")
        if metric == "rel_mse":
            ax.set_yscale("log")
        ax.set_xlabel("frame time, ms (stepmap-bench, full frame, median)")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(f"{path_base}.{ext}", dpi=110, metadata={"Date": None} if ext == "svg" else None)
    plt.close(fig)


def scene_grid(doc, path_base):
    rows, methods = doc["rows"], doc["methods"]
    scenes = sorted({r["scene"] for r in rows})
    cols = 3
    nrows = (len(scenes) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(11, 3 * nrows), squeeze=False)
    for k, scene in enumerate(scenes):
        ax = axes[k // cols][k % cols]
        for i, m in enumerate(methods):
            pts = aggregate(rows, m["name"], "mean_flip", {scene})
            if pts:
                colour, marker = style(i)
                ax.plot([p[1] for p in pts], [p[2] for p in pts], marker + "-", color=colour, ms=3, label=m["label"])
                for n, x, y in pts:
                    ax.annotate(str(n), (x, y), textcoords="offset points", xytext=(2, 2), fontsize=6, color=colour)
        train = any(r["training"] for r in rows if r["scene"] == scene)
        ax.set_title(scene + (" (training)" if train else ""), fontsize=9)
        ax.set_xscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlabel("frame ms")
        ax.set_ylabel("mean FLIP")
    for k in range(len(scenes), nrows * cols):
        axes[k // cols][k % cols].axis("off")
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(f"{path_base}.{ext}", dpi=100, metadata={"Date": None} if ext == "svg" else None)
    plt.close(fig)


def strip(scene, doc, renders, references, out_path):
    ref = metrics.read_exr(os.path.join(references, "exr", scene + ".exr"))
    mask = metrics.object_mask(ref)
    exposure = metrics.display_exposure(ref)
    tonemap = metrics.tonemap
    methods = [m for m in doc["methods"]
               if os.path.exists(os.path.join(renders, scene, f"{m['name']}_N{STRIP_RES[0]}.exr"))]
    if not methods:
        return False
    cols = 2 + len(STRIP_RES)
    fig, axes = plt.subplots(len(methods), cols, figsize=(1.6 * cols, 1.75 * len(methods)), squeeze=False)
    rows = {(r["method"], r["res"]): r for r in doc["rows"] if r["scene"] == scene}
    flip_res = 64
    for i, m in enumerate(methods):
        axes[i][0].imshow(tonemap(ref[..., :3], exposure))
        axes[i][0].set_title("reference" if i == 0 else "", fontsize=7)
        axes[i][0].set_ylabel(m["name"], fontsize=7)
        for j, n in enumerate(STRIP_RES):
            p = os.path.join(renders, scene, f"{m['name']}_N{n}.exr")
            ax = axes[i][1 + j]
            if os.path.exists(p):
                img = metrics.read_exr(p)[..., :3]
                ax.imshow(tonemap(img, exposure))
                r = rows.get((m["name"], n))
                ax.set_title(f"N={n}" + (f"  FLIP {r['mean_flip']:.3f}" if r else ""), fontsize=6)
        p = os.path.join(renders, scene, f"{m['name']}_N{flip_res}.exr")
        if os.path.exists(p):
            fm = metrics.flip_map(ref, metrics.read_exr(p)[..., :3])
            axes[i][-1].imshow(np.where(mask, fm, 0.0), cmap="magma", vmin=0, vmax=1)
            axes[i][-1].set_title(f"FLIP map N={flip_res}" if i == 0 else "", fontsize=6)
        for ax in axes[i]:
            ax.set_xticks([])
            ax.set_yticks([])
    fig.suptitle(f"{scene}: same exposure for every image", fontsize=8)
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)
    plt.close(fig)
    return True


def fmt(v, digits=3):
    if v is None:
        return "-"
    if isinstance(v, float) and (abs(v) >= 1000 or (abs(v) < 0.001 and v != 0)):
        return f"{v:.2e}"
    return f"{v:.{digits}f}" if isinstance(v, float) else str(v)


def summary(doc, path):
    """Markdown tables: the held-out comparison of the methods, then every row."""
    rows, methods = doc["rows"], doc["methods"]
    held = sorted({r["scene"] for r in rows if not r["training"]})
    train = sorted({r["scene"] for r in rows if r["training"]})
    out = ["<!-- Written by tools/chart/chart.py from docs/accuracy/results.json; do not edit. -->", "",
           f"Training scenes (calibration fit): {', '.join(train) or 'none'}. Held out: {', '.join(held)}.", "",
           "## Methods on the held-out scenes (mean over scenes and N)", "",
           "| method | mean FLIP | relMSE | mean radiance / reference | best N by FLIP (mean over scenes) |",
           "|---|---|---|---|---|"]
    for m in methods:
        rs = [r for r in rows if r["method"] == m["name"] and not r["training"]]
        if not rs:
            continue
        by_n = {}
        for r in rs:
            by_n.setdefault(r["res"], []).append(r["mean_flip"])
        best = min(by_n, key=lambda n: np.mean(by_n[n]))
        out.append(f"| {m['name']} | {np.mean([r['mean_flip'] for r in rs]):.3f} | "
                   f"{np.mean([r['rel_mse'] for r in rs]):.3g} | {np.mean([r['ratio'] for r in rs]):.2f} | "
                   f"{best} ({np.mean(by_n[best]):.3f}) |")
    out += ["", "## Every scene, method and N", "",
            "| scene | method | N | mean FLIP | relMSE | RMSE | PSNR dB | radiance / ref | frame ms |",
            "|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (r["scene"], [m["name"] for m in methods].index(r["method"]), r["res"])):
        out.append(f"| {r['scene']}{' (training)' if r['training'] else ''} | {r['method']} | {r['res']} | "
                   f"{r['mean_flip']:.3f} | {fmt(r['rel_mse'])} | {fmt(r['rmse'], 4)} | {r['psnr']:.1f} | "
                   f"{r['ratio']:.2f} | {fmt(r['frame_ms'], 1)} |")
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(path + ".tmp", path)


def main():
    ap = argparse.ArgumentParser(description="speed-accuracy chart and comparison strips")
    ap.add_argument("--results", default=os.path.join(ROOT, "docs", "accuracy", "results.json"))
    ap.add_argument("--renders", default=os.path.join(ROOT, "out", "accuracy"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "images", "accuracy"))
    ap.add_argument("--references", default=os.path.join(ROOT, "tests", "data", "references"))
    ap.add_argument("--summary", default=os.path.join(ROOT, "docs", "accuracy", "summary.md"))
    ap.add_argument("--no-strips", action="store_true")
    a = ap.parse_args()
    try:
        with open(a.results) as f:
            doc = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        print(f"chart: error: {a.results}: {e} (run tools/accuracy/accuracy.py first)", file=sys.stderr)
        sys.exit(1)
    os.makedirs(os.path.join(a.out, "strips"), exist_ok=True)
    scenes = sorted({r["scene"] for r in doc["rows"]})
    held_out = sorted({r["scene"] for r in doc["rows"] if not r["training"]})
    error_chart(doc, scenes, os.path.join(a.out, "accuracy_chart"),
                f"error against frame time, mean over {len(scenes)} reference scenes")
    if held_out and len(held_out) < len(scenes):
        error_chart(doc, held_out, os.path.join(a.out, "accuracy_chart_heldout"),
                    f"error against frame time, mean over the {len(held_out)} held-out scenes")
    scene_grid(doc, os.path.join(a.out, "accuracy_scenes"))
    summary(doc, a.summary)
    if not a.no_strips:
        for scene in scenes:
            if not strip(scene, doc, a.renders, a.references, os.path.join(a.out, "strips", scene + ".png")):
                print(f"chart: {scene}: no renders in {a.renders}; strip skipped (run tools/accuracy)", file=sys.stderr)
    print(f"chart: wrote {a.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
