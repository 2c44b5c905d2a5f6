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


def flip_map(reference_rgb, test_rgb):
    """HDR-FLIP error map (h, w) of two linear images; exposures chosen by FLIP from the reference."""
    import flip_evaluator as flip
    ref = np.ascontiguousarray(np.maximum(reference_rgb, 0.0).astype(np.float32))
    test = np.ascontiguousarray(np.maximum(test_rgb, 0.0).astype(np.float32))
    error, _, _ = flip.evaluate(ref, test, "HDR", inputsRGB=False, applyMagma=False, computeMeanError=False)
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
        fm = flip_map(reference_rgba[..., :3], test_rgb[..., :3])
        out["mean_flip"] = float(fm[mask].mean())
    return out
