"""A plainly written GWR, straight from the algorithm in :mod:`nico_life.gwr`'s docstring, to check
the compiled map against.

It does the same arithmetic in the same order as the kernel (sequential squared distances,
w += (eps * h) * (x - w), the same habituation expression), so results agree to rounding.
"""

from __future__ import annotations

import math

import numpy as np


class ReferenceGWR:
    def __init__(self, dim, params, *, rng):
        self.dim = dim
        self.p = params
        self.rng = rng
        self.w: dict[int, list[float]] = {}
        self.h: dict[int, float] = {}
        self.age: dict[tuple[int, int], int] = {}  # (smaller id, larger id) -> age
        self.next_id = 0

    def _add(self, w):
        i = self.next_id
        self.next_id += 1
        self.w[i] = [float(v) for v in w]
        self.h[i] = 1.0
        return i

    @staticmethod
    def _key(a, b):
        return (a, b) if a < b else (b, a)

    def neighbours(self, i):
        return [b if a == i else a for (a, b) in self.age if a == i or b == i]

    def fit(self, X, epochs):
        X = np.asarray(X, np.float64)
        if len(self.w) < 2:
            for j in self.rng.choice(len(X), 2, replace=False):
                self._add(X[j])
        for _ in range(epochs):
            for i in self.rng.permutation(len(X)):
                self.step(X[i])

    def step(self, x):
        p = self.p
        x = [float(v) for v in x]
        dist = {}
        for i, w in self.w.items():
            d = 0.0
            for k in range(self.dim):
                diff = x[k] - w[k]
                d += diff * diff
            dist[i] = d
        b, s = sorted(dist, key=lambda i: dist[i])[:2]
        self.age[self._key(b, s)] = 0
        activity = math.exp(-math.sqrt(dist[b]))
        if activity < p.activity_threshold and self.h[b] < p.habituation_threshold \
                and len(self.w) < p.max_neurons:
            r = self._add([(self.w[b][k] + x[k]) / 2.0 for k in range(self.dim)])
            self.age[self._key(r, b)] = 0
            self.age[self._key(r, s)] = 0
            del self.age[self._key(b, s)]
        else:
            hb = p.eps_b * self.h[b]
            self.w[b] = [self.w[b][k] + hb * (x[k] - self.w[b][k]) for k in range(self.dim)]
            for n in self.neighbours(b):
                hn = p.eps_n * self.h[n]
                self.w[n] = [self.w[n][k] + hn * (x[k] - self.w[n][k]) for k in range(self.dim)]
        self.h[b] = self.h[b] + p.tau_b * p.kappa * (1.0 - self.h[b]) - p.tau_b
        for n in self.neighbours(b):
            self.h[n] = self.h[n] + p.tau_n * p.kappa * (1.0 - self.h[n]) - p.tau_n
            self.age[self._key(b, n)] += 1
        for n in self.neighbours(b):
            if self.age[self._key(b, n)] > p.max_age:
                del self.age[self._key(b, n)]
        for i in list(self.w):
            if not self.neighbours(i):
                del self.w[i]
                del self.h[i]

    # the same views the fast map offers, sorted by id
    @property
    def ids(self):
        return np.array(sorted(self.w), np.int64)

    @property
    def weights(self):
        return np.array([self.w[i] for i in sorted(self.w)])

    @property
    def habituation(self):
        return np.array([self.h[i] for i in sorted(self.w)])

    @property
    def edges(self):
        return np.array(sorted(self.age), np.int64).reshape(-1, 2)

    @property
    def edge_ages(self):
        return np.array([self.age[e] for e in sorted(self.age)], np.int64)
