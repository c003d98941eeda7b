#!/usr/bin/env python3
"""Compare the content of two HDF5 files: the same groups, datasets (shape, dtype, values
bit for bit) and attributes. Exit 0 if identical, 1 with the first difference otherwise.

usage: compare_h5.py A.h5 B.h5
"""
import sys

import h5py
import numpy as np


def attrs_equal(a, b, where):
    if sorted(a.attrs.keys()) != sorted(b.attrs.keys()):
        return "%s: attributes %s vs %s" % (where, sorted(a.attrs.keys()), sorted(b.attrs.keys()))
    for k in a.attrs.keys():
        x, y = a.attrs[k], b.attrs[k]
        if not np.array_equal(np.asarray(x), np.asarray(y)):
            return "%s: attribute %s differs: %r vs %r" % (where, k, x, y)
    return None


def compare(a, b, where="/"):
    diff = attrs_equal(a, b, where)
    if diff:
        return diff
    if isinstance(a, h5py.Dataset):
        if not isinstance(b, h5py.Dataset):
            return "%s: dataset vs group" % where
        if a.shape != b.shape or a.dtype != b.dtype:
            return "%s: shape/dtype %s %s vs %s %s" % (where, a.shape, a.dtype, b.shape, b.dtype)
        x, y = a[()], b[()]
        if np.asarray(x).tobytes() != np.asarray(y).tobytes():
            return "%s: values differ" % where
        return None
    if not isinstance(b, h5py.Group):
        return "%s: group vs dataset" % where
    if sorted(a.keys()) != sorted(b.keys()):
        return "%s: members %s vs %s" % (where, sorted(a.keys()), sorted(b.keys()))
    for k in a.keys():
        d = compare(a[k], b[k], where.rstrip("/") + "/" + k)
        if d:
            return d
    return None


def main():
    with h5py.File(sys.argv[1], "r") as a, h5py.File(sys.argv[2], "r") as b:
        d = compare(a, b)
    if d:
        print("compare_h5: " + d, file=sys.stderr)
        sys.exit(1)
    print("compare_h5: identical content")


if __name__ == "__main__":
    main()
