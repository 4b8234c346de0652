#!/usr/bin/python3
"""scikit-learn RandomForestClassifier on features exported by `mosearch features`.

Protocol (the same as `bench_motion_search peer`): classes are labels; train on every subject
but HOLDOUT, test on HOLDOUT's simulated-sensor windows (kind 2). Prints training time, median
single-sample predict latency and accuracy.

usage: sklearn_peer.py FEATURES.csv HOLDOUT_SUBJECT TREES MTRY
"""
import csv
import statistics
import sys
import time

import numpy as np
from sklearn.ensemble import RandomForestClassifier


def main():
    path, holdout, trees, mtry = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    first = header.index("kind") + 1
    xtr, ytr, xte, yte = [], [], [], []
    for r in rows:
        test = r[3] == holdout
        if test and r[5] != "2":
            continue
        (xte if test else xtr).append([float(v) for v in r[first:]])
        (yte if test else ytr).append(r[2])
    xtr, xte = np.asarray(xtr, dtype=np.float32), np.asarray(xte, dtype=np.float32)
    clf = RandomForestClassifier(n_estimators=trees, max_features=mtry, criterion="entropy", n_jobs=2, random_state=1)
    t0 = time.perf_counter()
    clf.fit(xtr, ytr)
    train_s = time.perf_counter() - t0
    clf.set_params(n_jobs=1)
    lat, correct = [], 0
    for i in range(len(yte)):
        t0 = time.perf_counter()
        p = clf.predict(xte[i:i + 1])[0]
        lat.append((time.perf_counter() - t0) * 1e6)
        correct += p == yte[i]
    print(f"scikit-learn: train {train_s:.3f} s, predict median {statistics.median(lat):.1f} us, "
          f"accuracy {correct / len(yte):.3f} ({len(ytr)} train, {len(yte)} test, {xtr.shape[1]} features)")


if __name__ == "__main__":
    main()
