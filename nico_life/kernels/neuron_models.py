"""Compiled per-neuron local models (numba) for :mod:`nico_life.neuron_models`.

Each neuron of a map holds the sufficient statistics of a weighted least-squares fit, affine
``y ~ a + B (x - c)`` or quadratic (adding ``C_ij dx_i dx_j``), around its anchor ``c`` (where
the neuron was when it first learnt), with exponential forgetting: ``zz`` = sum of g z z^T and
``yz`` = sum of g y z^T over the samples it learnt from, ``z`` the model's terms at ``x - c``
(:func:`_features`), each sample weighted by ``g`` (its Gaussian nearness among the sample's
nearest neurons) and every earlier one by ``forgetting`` once more. The readout blends the
predictions of the few neurons nearest a query; a data-poor one among them answers with the
affine fit pooled over the statistics of the neurons nearest the query (:class:`Pool`). The
``*_reference`` functions are the numpy versions the tests check these against.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from nico_life.kernels.nearest import _k_nearest

DAMPING = 1e-3  # Levenberg-Marquardt damping, relative to the mean squared singular value
MAX_STEP = 10.0  # the longest step a descent takes, input units (degrees for the arm)
CONVERGED = 1e-4  # a descent whose step is shorter has converged (degrees: far below the servos)
CANDIDATES = 64  # neurons a descent gathers around where it is, to search for its blends

__all__ = ["Pool", "features_reference", "n_features", "descend", "servo", "servo_reference", "learn", "learn_reference", "solve", "solve_reference", "predict", "predict_reference",
           "inverse", "inverse_reference"]


class Pool(NamedTuple):
    """The statistics behind the models (row for row with them; their affine terms are enough,
    ``zz`` (n, d+1, d+1) and ``yz`` (n, m, d+1), though longer rows do too) and how a data-poor
    neuron pools them: in a blend, a neuron whose ``mass`` is below ``poor_mass`` (fewer samples than its
    model has parameters, near enough) answers with the affine fit at the query over the
    statistics of the ``size`` neurons nearest it, each weighted by its Gaussian nearness and
    shifted to the query. A neuron with enough samples answers from its own model."""

    mass: np.ndarray
    zz: np.ndarray
    yz: np.ndarray
    ridge: float
    size: int
    poor_mass: float


def _pool_args(pool: "Pool | None", n: int, m: int, dim: int, outputs: int):
    """The kernels' pooling arguments: ((mass, zz, yz, ridge, poor), neurons searched); without
    a pool no neuron is poor and the ``m`` nearest are searched."""
    if pool is None or pool.size <= 0:
        return (np.zeros(0), np.zeros((0, dim + 1, dim + 1)), np.zeros((0, outputs, dim + 1)),
                0.0, -1.0), m
    return (np.ascontiguousarray(pool.mass, np.float64), np.ascontiguousarray(pool.zz, np.float64),
            np.ascontiguousarray(pool.yz, np.float64), float(pool.ridge),
            float(pool.poor_mass)), max(m, min(int(pool.size), n))


def n_features(dim: int, degree: int) -> int:
    """The terms of a model of ``degree`` (1: affine; 2: quadratic) over ``dim`` inputs."""
    return 1 + dim + (dim * (dim + 1) // 2 if degree == 2 else 0)


@nb.njit(cache=True, nogil=True)
def _features(dx, z):
    """The model's terms at ``dx`` (an input less the anchor), in place: 1, dx, then when ``z``
    has room (a quadratic model) the products dx_i dx_j, i <= j."""
    d = dx.shape[0]
    z[0] = 1.0
    for c in range(d):
        z[1 + c] = dx[c]
    if z.shape[0] > d + 1:
        p = d + 1
        for i in range(d):
            for j in range(i, d):
                z[p] = dx[i] * dx[j]
                p += 1


def features_reference(dx: np.ndarray, n: int) -> np.ndarray:
    """:func:`_features` in numpy, for ``n`` terms: of one ``dx`` (d,), or of each row of (N, d)."""
    dx = np.asarray(dx, np.float64)
    d = dx.shape[-1]
    z = [np.ones(dx.shape[:-1]), *np.moveaxis(dx, -1, 0)]
    if n > d + 1:
        z += [dx[..., i] * dx[..., j] for i in range(d) for j in range(i, d)]
    return np.stack(z, axis=-1)


@nb.njit(cache=True, nogil=True)
def _weights(d2):
    """Gaussian nearness, the width set by the median squared distance (all 1 for one)."""
    med = np.median(d2)
    return np.exp(-d2 / (2.0 * max(med, 1e-9)))


@nb.njit(cache=True, nogil=True)
def _learn(points, ids, X, Y, W, k, forgetting, anchor, mass, zz, yz, touched):
    n_terms = zz.shape[1]
    idx = np.empty((1, k), np.int64)
    d2 = np.empty((1, k))
    z = np.empty(n_terms)
    dx = np.empty(X.shape[1])
    for i in range(X.shape[0]):
        _k_nearest(points, X[i:i + 1], k, idx, d2)
        g = _weights(d2[0]) * W[i]
        keep = forgetting if W[i] == 1.0 else forgetting ** W[i]
        for j in range(k):
            slot = idx[0, j]
            n = ids[slot]
            if mass[n] == 0.0:
                anchor[n] = points[slot]
            for c in range(dx.shape[0]):
                dx[c] = X[i, c] - anchor[n, c]
            _features(dx, z)
            zz[n] *= keep
            yz[n] *= keep
            mass[n] = keep * mass[n] + g[j]
            for a in range(n_terms):
                for b in range(n_terms):
                    zz[n, a, b] += g[j] * z[a] * z[b]
                for o in range(Y.shape[1]):
                    yz[n, o, a] += g[j] * Y[i, o] * z[a]
            touched[n] = True


def learn(points, ids, X, Y, *, k, forgetting, anchor, mass, zz, yz, touched,
          weights=None) -> None:
    """Fold the samples (X, Y) into the statistics of each one's ``k`` nearest neurons.

    Args:
        points, ids: the map's live neurons (weights and ids); the statistics arrays are indexed
            by id and updated in place, ``touched[id]`` set for every neuron that learnt.
        weights: each sample's weight (default 1): a sample of weight w counts w times a
            sample's nearness and forgets what came before by ``forgetting ** w``.
    """
    X = np.ascontiguousarray(X, np.float64)
    W = np.ones(len(X)) if weights is None else np.ascontiguousarray(weights, np.float64)
    _learn(np.ascontiguousarray(points, np.float64), np.asarray(ids, np.int64), X,
           np.ascontiguousarray(Y, np.float64), W, min(k, len(points)), float(forgetting),
           anchor, mass, zz, yz, touched)


def learn_reference(points, ids, X, Y, *, k, forgetting, anchor, mass, zz, yz, touched,
                    weights=None) -> None:
    """:func:`learn` in numpy."""
    k = min(k, len(points))
    W = np.ones(len(X)) if weights is None else np.asarray(weights, np.float64)
    for x, y, w in zip(np.asarray(X, np.float64), np.asarray(Y, np.float64), W):
        d2 = ((points - x) ** 2).sum(1)
        near = np.argsort(d2, kind="stable")[:k]
        g = w * np.exp(-d2[near] / (2 * max(np.median(d2[near]), 1e-9)))
        forgetting_w = forgetting ** w
        for slot, gj in zip(near, g):
            n = ids[slot]
            if mass[n] == 0.0:
                anchor[n] = points[slot]
            z = features_reference(x - anchor[n], zz.shape[1])
            zz[n] = forgetting_w * zz[n] + gj * np.outer(z, z)
            yz[n] = forgetting_w * yz[n] + gj * np.outer(y, z)
            mass[n] = forgetting_w * mass[n] + gj
            touched[n] = True


@nb.njit(cache=True, nogil=True)
def _solve(which, ridge, linear_below, dim, mass, zz, yz, coef):
    n_terms = zz.shape[1]
    for n in which:
        # a quadratic model with too few samples for its terms fits its affine part alone
        use = dim + 1 if n_terms > dim + 1 and mass[n] < linear_below else n_terms
        M = zz[n, :use, :use].copy()
        for c in range(1, use):  # shrink the slopes (and curvatures) towards zero, not the value
            M[c, c] += ridge * mass[n]
        for c in range(use):
            M[c, c] += 1e-12
        coef[n] = 0.0
        coef[n, :, :use] = np.linalg.solve(M, yz[n, :, :use].T.copy()).T


def solve(which, *, ridge, mass, zz, yz, coef, dim: int | None = None,
          linear_below: float = 0.0) -> None:
    """Each named neuron's model (``coef[id]``: the value at the anchor, the slopes, then for a
    quadratic model the curvature terms) from its statistics, in place.

    Args:
        dim: the inputs (None: the models are affine, one term more than their inputs).
        linear_below: a quadratic model whose mass is below this fits its affine part and
            leaves the curvatures at zero.
    """
    dim = zz.shape[1] - 1 if dim is None else int(dim)
    _solve(np.asarray(which, np.int64), float(ridge), float(linear_below), dim, mass, zz, yz, coef)


def solve_reference(which, *, ridge, mass, zz, yz, coef, dim: int | None = None,
                    linear_below: float = 0.0) -> None:
    """:func:`solve` in numpy."""
    n_terms = zz.shape[1]
    dim = n_terms - 1 if dim is None else int(dim)
    for n in which:
        use = dim + 1 if n_terms > dim + 1 and mass[n] < linear_below else n_terms
        M = zz[n, :use, :use] + np.diag(np.r_[1e-12, np.full(use - 1, ridge * mass[n] + 1e-12)])
        coef[n] = 0.0
        coef[n, :, :use] = np.linalg.solve(M, yz[n, :, :use].T).T


@nb.njit(cache=True, nogil=True)
def _predict_one(points, coef, anchor, pl, x, m, idx, d2, out, jac):
    _k_nearest(points, x.reshape(1, -1), idx.shape[1], idx, d2)
    _blend(coef, anchor, pl, x, m, idx, d2, out, jac)


@nb.njit(cache=True, nogil=True)
def _gather(points, x, cand, sub, centre):
    """The ``len(cand)`` neurons nearest ``x`` in index order (their weights in ``sub``), and
    the radius they fill (infinite when they are all the neurons)."""
    c = cand.shape[0]
    idx = np.empty((1, c), np.int64)
    d2 = np.empty((1, c))
    _k_nearest(points, x.reshape(1, -1), c, idx, d2)
    cand[:] = np.sort(idx[0])  # index order: ties fall as in a search over all of them
    for i in range(c):
        sub[i] = points[cand[i]]
    centre[:] = x
    return np.inf if c == points.shape[0] else np.sqrt(d2[0, c - 1])


@nb.njit(cache=True, nogil=True)
def _nearest_within(points, x, m, idx, d2, cand, sub, centre, radius):
    """The ``m`` neurons nearest ``x`` (as a search over all of them finds them), searched among
    the candidates gathered last, or gathered again around ``x`` when those may not hold them
    (``radius[0]`` <= 0: none gathered yet). Every neuron within the found m-th distance of
    ``x`` lies within that distance plus ``|x - centre|`` of the centre: inside the radius, it
    is a candidate."""
    for attempt in range(2):
        if radius[0] > 0.0:
            _k_nearest(sub, x.reshape(1, -1), m, idx, d2)
            dx = np.sqrt(((x - centre) ** 2).sum())
            if attempt == 1 or dx + np.sqrt(d2[0, m - 1]) < radius[0]:
                for j in range(m):
                    idx[0, j] = cand[idx[0, j]]
                return
        radius[0] = _gather(points, x, cand, sub, centre)


@nb.njit(cache=True, nogil=True)
def _pooled(anchor, pl, x, idx, d2, out, jac):
    """The affine fit at ``x`` over the statistics of all the neurons ``idx`` (value in ``out``,
    slopes in ``jac``): each one's shifted from its anchor to ``x`` (z' = T z, T = [[1, 0],
    [anchor - x, I]]), weighted by its Gaussian nearness, the slopes shrunk as :func:`solve`'s.
    Only the statistics' affine terms take part (a quadratic model's start with them)."""
    mass, zz, yz, ridge, _ = pl
    dim1 = x.shape[0] + 1
    g = _weights(d2[0])
    M = np.zeros((dim1, dim1))
    B = np.zeros((yz.shape[1], dim1))
    T = np.eye(dim1)
    total = 0.0
    for j in range(idx.shape[1]):
        s = idx[0, j]
        for c in range(1, dim1):
            T[c, 0] = anchor[s, c - 1] - x[c - 1]
        M += g[j] * (T @ zz[s, :dim1, :dim1] @ T.T)
        B += g[j] * (yz[s, :, :dim1] @ T.T)
        total += g[j] * mass[s]
    for c in range(1, dim1):
        M[c, c] += ridge * total
    for c in range(dim1):
        M[c, c] += 1e-12
    fit = np.linalg.solve(M, B.T.copy()).T
    out[:] = fit[:, 0]
    jac[:] = fit[:, 1:]


@nb.njit(cache=True, nogil=True)
def _blend(coef, anchor, pl, x, m, idx, d2, out, jac):
    """The blended prediction (``out``) and Jacobian (``jac``) of the ``m`` neurons
    nearest first in ``idx``; a data-poor one (mass below ``poor``) answers with the fit pooled
    over all of ``idx`` (:func:`_pooled`), computed once; ``pl``: (mass, zz, yz, ridge, poor)."""
    mass, poor = pl[0], pl[4]
    g = _weights(d2[0, :m])
    g /= g.sum()
    out[:] = 0.0
    jac[:] = 0.0
    pv = np.empty(coef.shape[1])
    pj = np.empty((coef.shape[1], x.shape[0]))
    pooled = False
    for j in range(m):
        s = idx[0, j]
        if poor > 0.0 and mass[s] < poor:
            if not pooled:
                _pooled(anchor, pl, x, idx, d2, pv, pj)
                pooled = True
            for o in range(coef.shape[1]):
                out[o] += g[j] * pv[o]
                for c in range(x.shape[0]):
                    jac[o, c] += g[j] * pj[o, c]
            continue
        if coef.shape[2] > x.shape[0] + 1:
            _add_quadratic(coef[s], anchor[s], x, g[j], out, jac)
            continue
        for o in range(coef.shape[1]):
            v = coef[s, o, 0]
            for c in range(x.shape[0]):
                v += coef[s, o, c + 1] * (x[c] - anchor[s, c])
                jac[o, c] += g[j] * coef[s, o, c + 1]
            out[o] += g[j] * v


@nb.njit(cache=True, nogil=True)
def _add_quadratic(c, a, x, w, out, jac):
    """Add ``w`` times a quadratic model's value (``c`` its terms, ``a`` its anchor) and
    Jacobian at ``x`` to ``out`` and ``jac``: d(dx_i dx_j)/dx_k is dx_j (k = i) plus dx_i (k = j)."""
    d = x.shape[0]
    for o in range(c.shape[0]):  # x - a inline: no array a call on the descent's path
        v = c[o, 0]
        for k in range(d):
            v += c[o, k + 1] * (x[k] - a[k])
            jac[o, k] += w * c[o, k + 1]
        p = d + 1
        for i in range(d):
            for j in range(i, d):
                v += c[o, p] * (x[i] - a[i]) * (x[j] - a[j])
                jac[o, i] += w * c[o, p] * (x[j] - a[j])
                jac[o, j] += w * c[o, p] * (x[i] - a[i])
                p += 1
        out[o] += w * v


@nb.njit(cache=True, nogil=True)
def _predict(points, coef, anchor, pl, X, m, k, out):
    idx = np.empty((1, k), np.int64)
    d2 = np.empty((1, k))
    jac = np.empty((coef.shape[1], X.shape[1]))
    for i in range(X.shape[0]):
        _predict_one(points, coef, anchor, pl, X[i], m, idx, d2, out[i], jac)


def predict(points, coef, anchor, X, *, m, pool: Pool | None = None) -> np.ndarray:
    """The blend of the predictions of the ``m`` modelled neurons nearest each query.

    Args:
        points, coef, anchor: the modelled neurons (weights, models, anchors), row for row.
        X: (Q, dim) queries.
        pool: their statistics, for the data-poor neurons to pool (:class:`Pool`); None: each
            neuron answers from its own model.

    Returns:
        (Q, out) predictions, each neuron's weighted by its Gaussian nearness.
    """
    X = np.ascontiguousarray(np.atleast_2d(X), np.float64)
    out = np.empty((len(X), coef.shape[1]))
    m = min(m, len(points))
    pl, k = _pool_args(pool, len(points), m, points.shape[1], coef.shape[1])
    _predict(points, coef, anchor, pl, X, m, k, out)
    return out


def predict_reference(points, coef, anchor, X, *, m, pool: Pool | None = None) -> np.ndarray:
    """:func:`predict` in numpy."""
    return np.array([_blend_reference(points, coef, anchor, x, m, pool)[0]
                     for x in np.atleast_2d(np.asarray(X, np.float64))])


@nb.njit(cache=True, nogil=True)
def _damped_step(J, r):
    """A Levenberg-Marquardt step J^T (J J^T + mu I)^-1 r, at most MAX_STEP long: a model read
    far from the neurons it was learnt at extrapolates, so a descent moves by small steps."""
    JJ = J @ J.T
    mu = DAMPING * np.trace(JJ) / JJ.shape[0] + 1e-12
    for c in range(JJ.shape[0]):
        JJ[c, c] += mu
    step = J.T @ np.linalg.solve(JJ, r)
    norm = np.sqrt((step ** 2).sum())
    if norm > MAX_STEP:
        step *= MAX_STEP / norm
    return step


@nb.njit(cache=True, nogil=True)
def _held_at_limits(q, step, free, lower, upper, act) -> bool:
    """Whether ``step`` pushes a free joint at its limit beyond it; ``act`` (in place): ``free``
    without those joints."""
    held = False
    for c in range(q.shape[0]):
        act[c] = free[c]
        if free[c] != 0.0 and ((q[c] <= lower[c] and step[c] < 0.0) or
                               (q[c] >= upper[c] and step[c] > 0.0)):
            act[c] = 0.0
            held = True
    return held


@nb.njit(cache=True, nogil=True)
def _descend(points, coef, anchor, pl, p, q, free, m, k, iterations, lower, upper, at_limits):
    """Gauss-Newton on the blended forward model from ``q`` (in place); returns the miss it
    predicts at the end. Its blends search the :data:`CANDIDATES` neurons around where it is
    (gathered again when it leaves them): the same neurons as a search over all, a few full
    passes a descent instead of one a step."""
    dim = q.shape[0]
    idx = np.empty((1, k), np.int64)
    d2 = np.empty((1, k))
    h = np.empty(coef.shape[1])
    jac = np.empty((coef.shape[1], dim))
    n_cand = min(max(CANDIDATES, 2 * k), points.shape[0])
    cand, sub = np.empty(n_cand, np.int64), np.empty((n_cand, dim))
    centre, radius = np.empty(dim), np.zeros(1)
    act = np.empty(dim)
    for _ in range(iterations):
        _nearest_within(points, q, k, idx, d2, cand, sub, centre, radius)
        _blend(coef, anchor, pl, q, m, idx, d2, h, jac)
        J = jac * free  # stuck joints do not move
        step = _damped_step(J, p - h)
        if at_limits and _held_at_limits(q, step, free, lower, upper, act):
            # a joint at its limit that the step pushes on cannot take its share: the others
            # take a step without it (clipped, the step would lose what that joint was to do)
            step = _damped_step(jac * act, p - h)
        for c in range(dim):
            q[c] = min(max(q[c] + step[c] * free[c], lower[c]), upper[c])
        if np.sqrt((step ** 2).sum()) < CONVERGED:
            break
    _nearest_within(points, q, k, idx, d2, cand, sub, centre, radius)
    _blend(coef, anchor, pl, q, m, idx, d2, h, jac)
    return np.sqrt(((h - p) ** 2).sum())


@nb.njit(cache=True, nogil=True)
def _inverse(points, coef, anchor, pl, outputs, starts_from, P, fixed, free, starts, m, k,
             iterations, lower, upper, at_limits, out):
    idx = np.empty((1, starts), np.int64)
    d2 = np.empty((1, starts))
    for i in range(P.shape[0]):
        _k_nearest(outputs, P[i:i + 1], starts, idx, d2)
        best = np.inf
        for j in range(starts):
            q = points[starts_from[idx[0, j]]].copy()
            for c in range(q.shape[0]):
                if free[c] == 0.0:
                    q[c] = fixed[c]
            miss = _descend(points, coef, anchor, pl, P[i], q, free, m, k, iterations, lower, upper,
                            at_limits)
            if miss < best:
                best = miss
                out[i] = q


@nb.njit(cache=True, nogil=True)
def _servo(points, coef, anchor, pl, q, delta, free, m, k, lower, upper):
    idx = np.empty((1, k), np.int64)
    d2 = np.empty((1, k))
    h = np.empty(coef.shape[1])
    jac = np.empty((coef.shape[1], q.shape[0]))
    _predict_one(points, coef, anchor, pl, q, m, idx, d2, h, jac)
    step = _damped_step(jac * free, delta)
    for c in range(q.shape[0]):
        q[c] = min(max(q[c] + step[c] * free[c], lower[c]), upper[c])


def servo(points, coef, anchor, q, delta, *, free, m, lower, upper,
          pool: Pool | None = None) -> np.ndarray:
    """One damped step from ``q`` that moves the output by ``delta`` to first order: the
    blended models' Jacobian at ``q``, not their value (a corrective sub-movement from a seen
    error)."""
    q = np.array(q, np.float64)
    m = min(m, len(points))
    pl, k = _pool_args(pool, len(points), m, points.shape[1], coef.shape[1])
    _servo(points, coef, anchor, pl, q, np.asarray(delta, np.float64),
           np.asarray(free, np.float64), m, k, np.asarray(lower, np.float64),
           np.asarray(upper, np.float64))
    return q


def servo_reference(points, coef, anchor, q, delta, *, free, m, lower, upper,
                    pool: Pool | None = None) -> np.ndarray:
    """:func:`servo` in numpy."""
    _, J = _blend_reference(points, coef, anchor, np.asarray(q, np.float64), m, pool)
    return np.clip(q + _damped_step_reference(J * free, delta) * free, lower, upper)


def descend(points, coef, anchor, p, q, *, free, m, iterations, lower, upper,
            pool: Pool | None = None, at_limits: bool = False) -> tuple[np.ndarray, float]:
    """One Gauss-Newton descent of :func:`inverse` from ``q``; returns the input it ends at and
    the miss the blended model predicts there."""
    q = np.array(q, np.float64)
    m = min(m, len(points))
    pl, k = _pool_args(pool, len(points), m, points.shape[1], coef.shape[1])
    miss = _descend(points, coef, anchor, pl, np.asarray(p, np.float64), q,
                    np.asarray(free, np.float64), m, k, int(iterations),
                    np.asarray(lower, np.float64), np.asarray(upper, np.float64), bool(at_limits))
    return q, float(miss)


def inverse(points, coef, anchor, outputs, P, *, starts_from=None, fixed, free, starts, m,
            iterations, lower, upper, pool: Pool | None = None,
            at_limits: bool = False) -> np.ndarray:
    """Inputs (e.g. joints) whose blended forward model gives each target output (e.g. a hand).

    Args:
        points, coef, anchor: the modelled neurons of the input map.
        outputs: each neuron's predicted output at its own weights: the ``starts`` nearest a
            target (among the rows ``starts_from``, default all) are the starting points of
            Gauss-Newton descents; the one whose end the model says lands nearest wins.
        P: (Q, out) targets.
        fixed, free: per input dimension, the value a stuck one keeps, and 1 (free) or 0 (stuck).
        m: neurons blended; iterations: Gauss-Newton steps; lower, upper: input limits.
        pool: the neurons' statistics, for the data-poor ones to pool (:class:`Pool`).
        at_limits: a joint at its limit that a step pushes on is left out of that step, and the
            others take one without it (False: the step is clipped, the joint's share lost; a
            target out of reach then ends the descent far from the nearest the limits allow).

    Returns:
        (Q, dim) the inputs.
    """
    P = np.ascontiguousarray(np.atleast_2d(P), np.float64)
    starts_from = np.arange(len(points)) if starts_from is None else np.asarray(starts_from, np.int64)
    out = np.empty((len(P), points.shape[1]))
    m = min(m, len(points))
    pl, k = _pool_args(pool, len(points), m, points.shape[1], coef.shape[1])
    _inverse(points, coef, anchor, pl, np.ascontiguousarray(outputs[starts_from]), starts_from, P,
             np.asarray(fixed, np.float64), np.asarray(free, np.float64),
             min(starts, len(starts_from)), m, k, int(iterations),
             np.asarray(lower, np.float64), np.asarray(upper, np.float64), bool(at_limits), out)
    return out


def inverse_reference(points, coef, anchor, outputs, P, *, starts_from=None, fixed, free, starts,
                      m, iterations, lower, upper, pool: Pool | None = None,
                      at_limits: bool = False) -> np.ndarray:
    """:func:`inverse` in numpy."""
    starts_from = np.arange(len(points)) if starts_from is None else np.asarray(starts_from)
    out = []
    for p in np.atleast_2d(np.asarray(P, np.float64)):
        d2 = ((outputs[starts_from] - p) ** 2).sum(1)
        best, best_miss = None, np.inf
        for s in starts_from[np.argsort(d2, kind="stable")[:min(starts, len(starts_from))]]:
            q = np.where(free == 0.0, fixed, points[s])
            for _ in range(iterations):
                h, J = _blend_reference(points, coef, anchor, q, m, pool)
                step = _damped_step_reference(J * free, p - h)
                held = (free != 0.0) & (((q <= lower) & (step < 0)) | ((q >= upper) & (step > 0)))
                if at_limits and held.any():  # as _held_at_limits: the others step without those joints
                    step = _damped_step_reference(J * np.where(held, 0.0, free), p - h)
                q = np.clip(q + step * free, lower, upper)
                if np.linalg.norm(step) < CONVERGED:
                    break
            miss = np.linalg.norm(_blend_reference(points, coef, anchor, q, m, pool)[0] - p)
            if miss < best_miss:
                best, best_miss = q, miss
        out.append(best)
    return np.array(out)


def _pooled_reference(points, anchor, pool, x, near):
    """:func:`_pooled` in numpy: the affine fit at ``x`` over the statistics of ``near``."""
    d2 = ((points[near] - x) ** 2).sum(1)
    g = np.exp(-d2 / (2 * max(np.median(d2), 1e-9)))
    dim1 = len(x) + 1
    M, B = np.zeros((dim1, dim1)), np.zeros((pool.yz.shape[1], dim1))
    for s, gs in zip(near, g):
        T = np.eye(dim1)
        T[1:, 0] = anchor[s] - x
        M += gs * T @ pool.zz[s, :dim1, :dim1] @ T.T
        B += gs * pool.yz[s, :, :dim1] @ T.T
    M += np.diag(np.r_[0.0, np.full(dim1 - 1, pool.ridge * (g * pool.mass[near]).sum())] + 1e-12)
    fit = np.linalg.solve(M, B.T).T
    return fit[:, 0], fit[:, 1:]


def _blend_reference(points, coef, anchor, x, m, pool=None):
    m = min(m, len(points))
    d2 = ((points - x) ** 2).sum(1)
    order = np.argsort(d2, kind="stable")
    near = order[:m]
    g = np.exp(-d2[near] / (2 * max(np.median(d2[near]), 1e-9)))
    g /= g.sum()
    pooled = None
    h, J = 0.0, 0.0
    for s, gj in zip(near, g):
        if pool is not None and pool.size > 0 and pool.mass[s] < pool.poor_mass:
            if pooled is None:
                pooled = _pooled_reference(points, anchor, pool, x,
                                           order[:max(m, min(pool.size, len(points)))])
            h, J = h + gj * pooled[0], J + gj * pooled[1]
        else:
            value, jac = _model_reference(coef[s], x - anchor[s])
            h, J = h + gj * value, J + gj * jac
    return h, J


def _model_reference(c, dx):
    """One model's value and Jacobian at ``dx`` from its anchor (affine or quadratic)."""
    z = features_reference(dx, c.shape[1])
    d = len(dx)
    dz = np.zeros((len(z), d))  # d z / d x
    dz[1:d + 1] = np.eye(d)
    for p, (i, j) in enumerate((i, j) for i in range(d) for j in range(i, d)):
        if d + 1 + p < len(z):
            dz[d + 1 + p, i] += dx[j]
            dz[d + 1 + p, j] += dx[i]
    return c @ z, c @ dz


def _damped_step_reference(J, r):
    JJ = J @ J.T
    JJ = JJ + (DAMPING * np.trace(JJ) / len(JJ) + 1e-12) * np.eye(len(JJ))
    step = J.T @ np.linalg.solve(JJ, r)
    norm = np.linalg.norm(step)
    return step * (MAX_STEP / norm) if norm > MAX_STEP else step
