"""Image error metrics of a stepmap render against a path-traced reference (docs/accuracy.md).

All metrics are taken over the object's pixels only: the mask is where the reference's alpha
(Mitsuba's coverage of the very mesh stepmap draws, from the same camera) is above 0.5. stepmap
rasterizes the same mesh with the same camera, so its coverage agrees except along the edges.
Images are linear RGB, float, shape (h, w, 3) (alpha is taken from the reference only).
"""
import numpy as np

# relMSE's epsilon, relative to the reference's mean over the mask: (s - r)^2 / (r^2 + eps) with
# eps = (REL_EPS * mean)^2, so that the metric does not change with the light's intensity and a
# pixel that is almost black in the reference does not dominate.
REL_EPS = 0.1


def read_exr(path):
    """Linear RGBA float32 array (h, w, 4) of an EXR file (through Mitsuba's Bitmap)."""
    import mitsuba as mi
    if not mi.variant():
        mi.set_variant("scalar_rgb")
    bitmap = mi.Bitmap(str(path))
    a = np.array(bitmap.convert(mi.Bitmap.PixelFormat.RGBA, mi.Struct.Type.Float32, srgb_gamma=False))
    return a.astype(np.float32)


def object_mask(reference_rgba):
    return reference_rgba[..., 3] > 0.5


def display_exposure(reference_rgba):
    """The exposure both images are shown at: the reference's 99th-percentile luminance on the
    object maps to 0.9. (The same for the strips, so what FLIP scores is what the strips show.)"""
    mask = object_mask(reference_rgba)
    lum = reference_rgba[..., :3].mean(axis=-1)[mask]
    return 0.9 / max(float(np.percentile(lum, 99)), 1e-12) if lum.size else 1.0


def tonemap(rgb, exposure):
    """Linear RGB -> displayed sRGB in [0, 1]: exposure, clamp, sRGB transfer function."""
    x = np.clip(rgb * exposure, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055).astype(np.float32)


def flip_map(reference_rgba, test_rgb):
    """LDR-FLIP error map (h, w) of the two images as displayed (display_exposure, tonemap).
    (HDR-FLIP would pick about 20 exposures for these mostly dark images: 20x the cost.)"""
    import flip_evaluator as flip
    e = display_exposure(reference_rgba)
    ref = np.ascontiguousarray(tonemap(reference_rgba[..., :3], e))
    test = np.ascontiguousarray(tonemap(test_rgb[..., :3], e))
    error, _, _ = flip.evaluate(ref, test, "LDR", inputsRGB=True, applyMagma=False, computeMeanError=False)
    error = np.asarray(error, dtype=np.float32)
    return error[..., 0] if error.ndim == 3 else error


def compare(reference_rgba, test_rgb, with_flip=True):
    """Metrics dict: rel_mse, rmse, psnr, mean_flip, mean_ref, mean_test, ratio (test / ref mean)."""
    mask = object_mask(reference_rgba)
    r = reference_rgba[..., :3][mask].astype(np.float64)
    s = test_rgb[..., :3][mask].astype(np.float64)
    if r.size == 0:
        raise ValueError("the reference covers no pixel")
    mean_ref = float(r.mean())
    mean_test = float(s.mean())
    eps = (REL_EPS * mean_ref) ** 2
    diff2 = (s - r) ** 2
    mse = float(diff2.mean())
    peak = float(r.max())
    out = {
        "pixels": int(mask.sum()),
        "rel_mse": float((diff2 / (r * r + eps)).mean()),
        "rmse": float(np.sqrt(mse)),
        "psnr": float(10.0 * np.log10(peak * peak / mse)) if mse > 0 else float("inf"),
        "mean_ref": mean_ref,
        "mean_test": mean_test,
        "ratio": mean_test / mean_ref if mean_ref > 0 else float("nan"),
    }
    if with_flip:
        fm = flip_map(reference_rgba, test_rgb)
        out["mean_flip"] = float(fm[mask].mean())
    return out
