"""A copy of a trajectory with its position and velocity values stored as float32 (as a
single-precision dump or an XTC keeps them), for the storage row of docs/tradeoffs.md.

usage: /usr/bin/python3 float32_copy.py IN.h5 OUT.h5
"""
import os
import shutil
import sys

import h5py
import numpy as np


def float32_copy(src, dst):
    tmp = dst + ".tmp"
    shutil.copyfile(src, tmp)
    with h5py.File(tmp, "r+") as f:
        for name in ("particles/all/position/value", "particles/all/velocity/value"):
            old = f[name]
            data, attrs, chunks = old[()].astype(np.float32), dict(old.attrs), old.chunks
            del f[name]
            new = f.create_dataset(name, data=data, chunks=chunks, maxshape=(None,) + data.shape[1:])
            for k, v in attrs.items():
                new.attrs[k] = v
    os.replace(tmp, dst)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: float32_copy.py IN.h5 OUT.h5")
    float32_copy(sys.argv[1], sys.argv[2])
