#!/usr/bin/env python3
"""Writes the committed .npy files: the density volume of the reference scene bunny_npy_back
(tests/data/references/fields/strata_32.npy) and the bad .npy inputs of tests/data/bad/ (each
wrong in one way, listed in tests/data/bad/README.md). Deterministic; run from anywhere:
    python3 tests/data/make_npy_files.py
Needs numpy (the tools' environment, scripts/setup-python.sh, has it)."""
import os
import struct

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
BAD = os.path.join(HERE, "bad")
FIELDS = os.path.join(HERE, "references", "fields")


def header(descr, shape, fortran=False, version=(1, 0), dict_text=None):
    """The .npy magic and header for `descr` and `shape`, padded to 64 bytes as numpy does."""
    if dict_text is None:
        dims = ", ".join(str(n) for n in shape) + ("," if len(shape) == 1 else "")
        dict_text = "{'descr': '%s', 'fortran_order': %s, 'shape': (%s), }" % (descr, fortran, dims)
    length_bytes = 2 if version[0] == 1 else 4
    unpadded = 8 + length_bytes + len(dict_text) + 1
    text = dict_text + " " * ((unpadded + 63) // 64 * 64 - unpadded) + "\n"
    size = struct.pack("<H" if length_bytes == 2 else "<I", len(text))
    return b"\x93NUMPY" + bytes(version) + size + text.encode("latin1")


def write(name, data):
    with open(os.path.join(BAD, name), "wb") as f:
        f.write(data)


def strata(n=32):
    """Bent layers of denser medium (strata) with one dense lump: shape (z, y, x), float32,
    values in [0.5, 3.5]; coordinates u in [0, 1] across the object's box."""
    u = np.linspace(0.0, 1.0, n)
    z, y, x = np.meshgrid(u, u, u, indexing="ij")
    bend = 0.12 * np.sin(2 * np.pi * x) + 0.06 * np.cos(2 * np.pi * z)
    layers = 0.5 + 0.5 * np.cos(2 * np.pi * 3.0 * (y + bend))
    lump = np.exp(-((x - 0.35) ** 2 + (y - 0.55) ** 2 + (z - 0.5) ** 2) / (2 * 0.12 ** 2))
    d = 0.5 + 2.0 * layers ** 4 + 1.0 * lump
    return d.astype(np.float32)


def main():
    os.makedirs(FIELDS, exist_ok=True)
    np.save(os.path.join(FIELDS, "strata_32.npy"), strata())

    small = np.ones((2, 2, 2), dtype="<f4").tobytes()  # 8 values, 32 bytes
    write("npy_bad_magic.npy", b"NUMPY\x01\x00" + small)
    write("npy_version.npy", header("<f4", (2, 2, 2), version=(9, 0)) + small)
    write("npy_truncated_header.npy", header("<f4", (2, 2, 2))[:40])
    write("npy_bad_header.npy", header("<f4", (2, 2, 2),
                                       dict_text="{'descr': '<f4' 'fortran_order': False, 'shape': (2, 2, 2), }") + small)
    write("npy_int32.npy", header("<i4", (2, 2, 2)) + np.ones((2, 2, 2), dtype="<i4").tobytes())
    write("npy_fortran.npy", header("<f4", (2, 2, 2), fortran=True) + small)
    write("npy_2d.npy", header("<f4", (4, 2)) + small)
    write("npy_short_data.npy", header("<f4", (2, 2, 2)) + small[:28])
    nan = np.ones((2, 2, 2), dtype="<f4")
    nan[1, 0, 1] = np.nan
    write("npy_nan.npy", header("<f4", (2, 2, 2)) + nan.tobytes())
    negative = np.ones((2, 2, 2), dtype="<f8")
    negative[0, 1, 0] = -0.5
    write("npy_negative.npy", header("<f8", (2, 2, 2)) + negative.tobytes())


if __name__ == "__main__":
    main()
