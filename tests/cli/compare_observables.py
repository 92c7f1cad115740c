#!/usr/bin/python3
"""Compares the datasets under some groups of two HDF5 documents, bit for bit.

  compare_observables.py A.h5 B.h5 [--prefix /analysis ...] [--attrs]

Every dataset under each prefix (default /analysis, /observables,
/particles/all/nonaffine_displacement, /particles/all/fluctuation_velocity) must exist in both with the same shape, type and
values; NaN equals NaN (same positions), other values compare exactly. --attrs also
compares the datasets' and groups' attributes. Prints the count of datasets compared;
exit 1 on any difference (each listed), 2 on a usage error.
"""
import argparse
import sys

import h5py
import numpy as np

DEFAULT_PREFIXES = ["/analysis", "/observables", "/particles/all/nonaffine_displacement", "/particles/all/fluctuation_velocity"]


def objects(f, prefix):
    """{path: object} of every dataset and group under prefix, prefix included, through
    soft and external links too (visititems stops at external links: a document that
    carries its input by reference holds them)."""
    out = {}
    if prefix not in f:
        return out
    seen = set()

    def walk(path, obj):
        out[path] = obj
        if not isinstance(obj, h5py.Group):
            return
        key = (obj.file.filename, h5py.h5o.get_info(obj.id).addr)
        if key in seen:  # a cycle of links
            return
        seen.add(key)
        for name in obj:
            child = obj.get(name)
            if child is None:
                out[path.rstrip("/") + "/" + name] = None  # a dangling link
            else:
                walk(path.rstrip("/") + "/" + name, child)

    walk(prefix if prefix.startswith("/") else "/" + prefix, f[prefix])
    return out


def same_values(a, b):
    """Datasets a and b: same shape, type and values (NaN == NaN)."""
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    x, y = np.asarray(a[()]), np.asarray(b[()])
    return bool(np.array_equal(x, y, equal_nan=x.dtype.kind in "fc"))


def same_attr(x, y):
    x, y = np.asarray(x), np.asarray(y)
    if x.dtype.kind in "fc" and y.dtype.kind in "fc":
        return x.shape == y.shape and bool(np.array_equal(x, y, equal_nan=True))
    return x.shape == y.shape and bool(np.all(x == y))


def compare(fa, fb, prefixes, attrs):
    diffs, count = [], 0
    for prefix in prefixes:
        oa, ob = objects(fa, prefix), objects(fb, prefix)
        if not oa and not ob:
            print(f"note: {prefix} is in neither document")
        for path in sorted(set(oa) ^ set(ob)):
            diffs.append(f"{path}: only in {'A' if path in oa else 'B'}")
        for path in sorted(set(oa) & set(ob)):
            a, b = oa[path], ob[path]
            if a is None or b is None:
                diffs.append(f"{path}: a link to nothing in {'A' if a is None else 'B'}")
                continue
            if isinstance(a, h5py.Dataset) != isinstance(b, h5py.Dataset):
                diffs.append(f"{path}: a dataset in one, a group in the other")
                continue
            if isinstance(a, h5py.Dataset):
                count += 1
                if not same_values(a, b):
                    diffs.append(f"{path}: values, shape or type differ")
            if attrs:
                for name in sorted(set(a.attrs) | set(b.attrs)):
                    if name not in a.attrs or name not in b.attrs or not same_attr(a.attrs[name], b.attrs[name]):
                        diffs.append(f"{path}@{name}: attribute differs")
    return count, diffs


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--prefix", action="append", help="group or dataset to compare (repeatable)")
    p.add_argument("--attrs", action="store_true", help="compare attributes too")
    args = p.parse_args()
    with h5py.File(args.a, "r") as fa, h5py.File(args.b, "r") as fb:
        count, diffs = compare(fa, fb, args.prefix or DEFAULT_PREFIXES, args.attrs)
    for d in diffs:
        print("DIFF", d)
    print(f"{count} datasets compared, {len(diffs)} differences")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
