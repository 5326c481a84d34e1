"""Compiled inner loop of the GWR map (numba).

The GWR update is sequential, so the whole per-sample step runs compiled. The map's state lives in
plain arrays owned by :class:`nico_life.gwr.GWR`; these functions mutate them in place.

Layout, all indexed by *slot* (0..n-1, packed: removal moves the last slot into the hole):
  W (cap, dim) weights, H (cap,) habituation, ids (cap,) stable neuron ids,
  nbr/age (cap, K) adjacency lists with edge ages (every edge is stored at both ends), deg (cap,).
  id_slot (idcap,) maps a stable id to its slot (-1 once removed).
Journal: dirty (cap,) flags, dlog (ids of touched neurons), rlog (ids of removed neurons),
  elog (pairs of ids of removed edges).
Spatial hash grid for exact nearest-neighbour search: gh (M,) bucket heads, gnext/gprev (cap,)
  bucket chains, gcell (cap, dim) the integer cell of each neuron.
ctr (int64): [n, next_id, dcount, rcount, n_at_grid_build, use_grid, ecount].
par (float64): [a_T, h_T, eps_b, eps_n, tau_b, tau_n, kappa, max_age, max_neurons, 1/cell_size].

A step never half-happens: it first checks that every array has room and otherwise returns a
NEED_* code before touching anything, so the Python side grows the arrays and resumes.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

OK = 0
NEED_NEURONS = 1
NEED_DEGREE = 2
NEED_IDS = 3
NEED_LOG = 4
NEED_REGRID = 5

C_N, C_NEXT_ID, C_DCOUNT, C_RCOUNT, C_GRID_N, C_USE_GRID, C_ECOUNT = range(7)
P_AT, P_HT, P_EPS_B, P_EPS_N, P_TAU_B, P_TAU_N, P_KAPPA, P_MAX_AGE, P_MAX_N, P_HINV = range(10)

# Below this many neurons a plain scan is faster than the grid.
GRID_MIN_NEURONS = 48
# Grid cell edge as a multiple of the median nearest-neighbour spacing (measured best in 3-D and
# 4-D maps of 6000 neurons: smaller cells probe many empty cells, larger ones scan crowded cells).
CELL_PER_SPACING = 3.0

_jit = nb.njit(cache=True, nogil=True)


@_jit
def _dist2(x, W, j):
    d = 0.0
    for k in range(x.shape[0]):
        diff = x[k] - W[j, k]
        d += diff * diff
    return d


@_jit
def _bucket(cell, mask):
    h = np.uint64(1469598103934665603)
    for k in range(cell.shape[0]):
        h ^= np.uint64(cell[k] & 0xFFFFFFFF)
        h *= np.uint64(1099511628211)
        h ^= h >> np.uint64(29)
    return np.int64(h & np.uint64(mask))


@_jit
def _cell_of(x, hinv, out):
    for k in range(x.shape[0]):
        out[k] = np.int64(math.floor(x[k] * hinv))


@_jit
def _grid_insert(j, W, gh, gnext, gprev, gcell, hinv):
    _cell_of(W[j], hinv, gcell[j])
    b = _bucket(gcell[j], gh.shape[0] - 1)
    head = gh[b]
    gnext[j] = head
    gprev[j] = -1
    if head >= 0:
        gprev[head] = j
    gh[b] = j


@_jit
def _grid_unlink(j, gh, gnext, gprev, gcell):
    p = gprev[j]
    q = gnext[j]
    if p >= 0:
        gnext[p] = q
    else:
        gh[_bucket(gcell[j], gh.shape[0] - 1)] = q
    if q >= 0:
        gprev[q] = p


@_jit
def _grid_update(j, W, gh, gnext, gprev, gcell, hinv, tmp):
    _cell_of(W[j], hinv, tmp)
    same = True
    for k in range(tmp.shape[0]):
        if tmp[k] != gcell[j, k]:
            same = False
            break
    if not same:
        _grid_unlink(j, gh, gnext, gprev, gcell)
        _grid_insert(j, W, gh, gnext, gprev, gcell, hinv)


@_jit
def grid_rebuild(n, W, gh, gnext, gprev, gcell, hinv):
    gh[:] = -1
    for j in range(n):
        _grid_insert(j, W, gh, gnext, gprev, gcell, hinv)


@_jit
def _scan_top2(x, W, n):
    b1 = np.inf
    b2 = np.inf
    i1 = -1
    i2 = -1
    for j in range(n):
        d = _dist2(x, W, j)
        if d < b2:
            if d < b1:
                b2 = b1
                i2 = i1
                b1 = d
                i1 = j
            else:
                b2 = d
                i2 = j
    return i1, b1, i2, b2


@_jit
def _box2(off, frac):
    """Squared distance, in cells, from the query to the nearest point of the cell at ``off``."""
    box = 0.0
    for k in range(off.shape[0]):
        o = off[k]
        if o > 0:
            g = o - frac[k]
            box += g * g
        elif o < 0:
            g = frac[k] - o - 1.0
            box += g * g
    return box


@_jit
def _walk_cell(x, W, j, gnext, gcell, cell, i1, b1, i2, b2, visited):
    """The best two so far, updated with the neurons of ``cell`` (its bucket's chain from slot
    ``j``; other cells hashed to the same bucket are skipped)."""
    dim = x.shape[0]
    while j >= 0:
        same = True
        for k in range(dim):
            if gcell[j, k] != cell[k]:
                same = False
                break
        if same:
            visited += 1
            d = _dist2(x, W, j)
            if d < b2:
                if d < b1:
                    b2 = b1
                    i2 = i1
                    b1 = d
                    i1 = j
                else:
                    b2 = d
                    i2 = j
        j = gnext[j]
    return i1, b1, i2, b2, visited


@_jit
def _grid_top2(x, W, n, gh, gnext, gcell, hinv, offs, offs_lb, qc, cell, frac):
    """Exact best and second-best neuron.

    ``offs`` lists the cell offsets within a radius R, sorted by a lower bound of their distance
    (in cells); the walk stops as soon as no remaining cell can hold a closer neuron, and falls back
    to a full scan when the answer lies beyond R.
    """
    dim = x.shape[0]
    margin = 1.0
    for k in range(dim):
        u = x[k] * hinv
        qc[k] = np.int64(math.floor(u))
        f = u - qc[k]
        frac[k] = f
        margin = min(margin, f, 1.0 - f)
    h2 = 1.0 / (hinv * hinv)
    mask = gh.shape[0] - 1
    # every cell beyond the table lies at least (radius + margin) cells away: a bound that grows
    # along the sorted table must not pass it, or a neuron just outside would be missed
    radius = 0
    for k in range(dim):
        radius = max(radius, abs(offs[offs.shape[0] - 1, k]))
    outside = (radius + margin) * (radius + margin)
    b1 = np.inf
    b2 = np.inf
    i1 = -1
    i2 = -1
    visited = 0
    for t in range(offs.shape[0]):
        if i2 >= 0 and min(offs_lb[t], outside) * h2 >= b2:
            return i1, b1, i2, b2
        if i2 >= 0 and _box2(offs[t], frac) * h2 >= b2:
            continue
        for k in range(dim):
            cell[k] = qc[k] + offs[t, k]
        i1, b1, i2, b2, visited = _walk_cell(x, W, gh[_bucket(cell, mask)], gnext, gcell, cell,
                                             i1, b1, i2, b2, visited)
        if visited >= n:
            return i1, b1, i2, b2
    reach = (radius + margin) / hinv
    if i2 >= 0 and b2 <= reach * reach:
        return i1, b1, i2, b2
    return _scan_top2(x, W, n)  # far from every neuron: the answer lies beyond the table


@_jit
def _top2(x, W, ctr, par, gh, gnext, gcell, offs, offs_lb, qc, cell, frac):
    n = ctr[C_N]
    if ctr[C_USE_GRID] == 1:
        return _grid_top2(x, W, n, gh, gnext, gcell, par[P_HINV], offs, offs_lb, qc, cell, frac)
    return _scan_top2(x, W, n)


@_jit
def bmu_rows(X, W, ctr, par, gh, gnext, gcell, offs, offs_lb, out_slot, out_d2):
    """Nearest neuron of every row of X, on this thread: for the few rows of a readout's query,
    where waking the worker threads of :func:`bmu_batch` costs more than the search."""
    dim = X.shape[1]
    qc = np.empty(dim, np.int64)
    cell = np.empty(dim, np.int64)
    frac = np.empty(dim)
    for t in range(X.shape[0]):
        i1, b1, _, _ = _top2(X[t], W, ctr, par, gh, gnext, gcell, offs, offs_lb, qc, cell, frac)
        out_slot[t] = i1
        out_d2[t] = b1


@nb.njit(cache=True, nogil=True, parallel=True)
def bmu_batch(X, W, ctr, par, gh, gnext, gcell, offs, offs_lb, out_slot, out_d2):
    """Nearest neuron of every row of X; read-only, so the rows are split across the cores."""
    chunks = 8
    step = (X.shape[0] + chunks - 1) // chunks
    for c in nb.prange(chunks):
        a, b = c * step, min((c + 1) * step, X.shape[0])
        if a < b:
            bmu_rows(X[a:b], W, ctr, par, gh, gnext, gcell, offs, offs_lb, out_slot[a:b],
                     out_d2[a:b])


@_jit
def _find(nbr, deg, u, v):
    for k in range(deg[u]):
        if nbr[u, k] == v:
            return k
    return -1


@_jit
def _mark(j, ids, dirty, dlog, ctr):
    if dirty[j] == 0:
        dirty[j] = 1
        dlog[ctr[C_DCOUNT]] = ids[j]
        ctr[C_DCOUNT] += 1


@_jit
def _log_edge(u, v, ids, elog, ctr):
    e = ctr[C_ECOUNT]
    a, b = ids[u], ids[v]
    elog[e, 0] = min(a, b)
    elog[e, 1] = max(a, b)
    ctr[C_ECOUNT] = e + 1


@_jit
def _add_edge(u, v, nbr, age, deg):
    nbr[u, deg[u]] = v
    age[u, deg[u]] = 0
    deg[u] += 1
    nbr[v, deg[v]] = u
    age[v, deg[v]] = 0
    deg[v] += 1


@_jit
def _drop_half(u, v, nbr, age, deg):
    k = _find(nbr, deg, u, v)
    last = deg[u] - 1
    nbr[u, k] = nbr[u, last]
    age[u, k] = age[u, last]
    deg[u] = last


@_jit
def _remove_neuron(j, W, H, ids, nbr, age, deg, id_slot, dirty, edirty, rlog, ctr,
                        gh, gnext, gprev, gcell, hinv):
    """Remove isolated neuron j; the last slot moves into its place (grid kept consistent)."""
    use_grid = ctr[C_USE_GRID] == 1
    rid = ids[j]
    rlog[ctr[C_RCOUNT]] = rid
    ctr[C_RCOUNT] += 1
    id_slot[rid] = -1
    if use_grid:
        _grid_unlink(j, gh, gnext, gprev, gcell)
    last = ctr[C_N] - 1
    if j != last:
        if use_grid:
            _grid_unlink(last, gh, gnext, gprev, gcell)
        W[j] = W[last]
        H[j] = H[last]
        ids[j] = ids[last]
        deg[j] = deg[last]
        nbr[j] = nbr[last]
        age[j] = age[last]
        dirty[j] = dirty[last]
        edirty[j] = edirty[last]
        id_slot[ids[j]] = j
        for k in range(deg[j]):
            m = nbr[j, k]
            nbr[m, _find(nbr, deg, m, last)] = j
        if use_grid:
            _grid_insert(j, W, gh, gnext, gprev, gcell, hinv)
    dirty[last] = 0
    edirty[last] = 0
    ctr[C_N] = last


@_jit
def train(X, order, start, W, H, ids, nbr, age, deg, id_slot, dirty, edirty, dlog, rlog, elog, ctr, par,
          gh, gnext, gprev, gcell, offs, offs_lb):
    """Train on X[order[start:]]; return (index reached, status)."""
    dim = X.shape[1]
    K = nbr.shape[1]
    cap = W.shape[0]
    qc = np.empty(dim, np.int64)
    cell = np.empty(dim, np.int64)
    frac = np.empty(dim)
    expired = np.empty(K, np.int64)
    a_t = par[P_AT]
    h_t = par[P_HT]
    eps_b = par[P_EPS_B]
    eps_n = par[P_EPS_N]
    tau_b = par[P_TAU_B]
    tau_n = par[P_TAU_N]
    kappa = par[P_KAPPA]
    max_age = np.int64(par[P_MAX_AGE])
    max_n = np.int64(par[P_MAX_N])
    hinv = par[P_HINV]
    for i in range(start, order.shape[0]):
        n = ctr[C_N]
        use_grid = ctr[C_USE_GRID] == 1
        if (not use_grid and n >= GRID_MIN_NEURONS) or (use_grid and n > 2 * ctr[C_GRID_N]):
            return i, NEED_REGRID
        if n >= cap and n < max_n:
            return i, NEED_NEURONS
        if ctr[C_NEXT_ID] >= id_slot.shape[0]:
            return i, NEED_IDS
        if ctr[C_DCOUNT] + K + 4 > dlog.shape[0] or ctr[C_RCOUNT] + K + 2 > rlog.shape[0] or \
                ctr[C_ECOUNT] + K + 2 > elog.shape[0]:
            return i, NEED_LOG
        x = X[order[i]]
        b, db, s, _ = _top2(x, W, ctr, par, gh, gnext, gcell, offs, offs_lb, qc, cell, frac)
        if deg[b] >= K - 1 or deg[s] >= K - 1:
            return i, NEED_DEGREE

        kb = _find(nbr, deg, b, s)
        if kb >= 0:
            age[b, kb] = 0
            age[s, _find(nbr, deg, s, b)] = 0
        else:
            _add_edge(b, s, nbr, age, deg)
        _mark(b, ids, dirty, dlog, ctr)
        _mark(s, ids, dirty, dlog, ctr)
        edirty[b] = 1  # the BMU's edges are connected, re-aged or removed this step

        activity = math.exp(-math.sqrt(db))
        if activity < a_t and H[b] < h_t and n < max_n:
            r = n
            for k in range(dim):
                W[r, k] = (W[b, k] + x[k]) / 2.0
            H[r] = 1.0
            new_id = ctr[C_NEXT_ID]
            ids[r] = new_id
            id_slot[new_id] = r
            ctr[C_NEXT_ID] = new_id + 1
            deg[r] = 0
            dirty[r] = 0
            edirty[r] = 1
            ctr[C_N] = n + 1
            _add_edge(r, b, nbr, age, deg)
            _add_edge(r, s, nbr, age, deg)
            _drop_half(b, s, nbr, age, deg)
            _drop_half(s, b, nbr, age, deg)
            _log_edge(b, s, ids, elog, ctr)
            _mark(r, ids, dirty, dlog, ctr)
            if use_grid:
                _grid_insert(r, W, gh, gnext, gprev, gcell, hinv)
        else:
            hb = eps_b * H[b]
            for k in range(dim):
                W[b, k] += hb * (x[k] - W[b, k])
            if use_grid:
                _grid_update(b, W, gh, gnext, gprev, gcell, hinv, cell)
            for q in range(deg[b]):
                m = nbr[b, q]
                hm = eps_n * H[m]
                for k in range(dim):
                    W[m, k] += hm * (x[k] - W[m, k])
                if use_grid:
                    _grid_update(m, W, gh, gnext, gprev, gcell, hinv, cell)

        H[b] = H[b] + tau_b * kappa * (1.0 - H[b]) - tau_b
        n_exp = 0
        for q in range(deg[b]):
            m = nbr[b, q]
            H[m] = H[m] + tau_n * kappa * (1.0 - H[m]) - tau_n
            _mark(m, ids, dirty, dlog, ctr)
            age[b, q] += 1
            age[m, _find(nbr, deg, m, b)] += 1
            if age[b, q] > max_age:
                expired[n_exp] = m
                n_exp += 1
        b_id = ids[b]
        for e in range(n_exp):
            m = expired[e]
            _drop_half(b, m, nbr, age, deg)
            _drop_half(m, b, nbr, age, deg)
            _log_edge(b, m, ids, elog, ctr)
            expired[e] = ids[m]  # slots move as neurons are removed: keep ids from here on
        for e in range(n_exp):
            m = id_slot[expired[e]]
            if deg[m] == 0:
                _remove_neuron(m, W, H, ids, nbr, age, deg, id_slot, dirty, edirty, rlog, ctr,
                                    gh, gnext, gprev, gcell, hinv)
        b = id_slot[b_id]
        if deg[b] == 0:
            _remove_neuron(b, W, H, ids, nbr, age, deg, id_slot, dirty, edirty, rlog, ctr,
                                gh, gnext, gprev, gcell, hinv)
    return order.shape[0], OK


@_jit
def drain(dlog, dcount, ids, nbr, age, deg, id_slot, dirty, edirty):
    """Collect the touched neurons (alive) and the edges that changed: those incident to a neuron
    whose edges were touched (a BMU or a new neuron)."""
    slots = np.empty(dcount, np.int64)
    ns = 0
    for t in range(dcount):
        j = id_slot[dlog[t]]
        if j >= 0:
            slots[ns] = j
            ns += 1
    slots = slots[:ns]
    ne = 0
    for t in range(ns):
        if edirty[slots[t]]:
            ne += deg[slots[t]]
    edges = np.empty((ne, 2), np.int64)
    ages = np.empty(ne, np.int64)
    e = 0
    for t in range(ns):
        j = slots[t]
        if not edirty[j]:
            continue
        for q in range(deg[j]):
            m = nbr[j, q]
            # an edge between two such neurons is emitted once, from its smaller id
            if edirty[m] == 0 or ids[j] < ids[m]:
                a = ids[j]
                c = ids[m]
                edges[e, 0] = min(a, c)
                edges[e, 1] = max(a, c)
                ages[e] = age[j, q]
                e += 1
    for t in range(ns):
        dirty[slots[t]] = 0
        edirty[slots[t]] = 0
    return slots, edges[:e], ages[:e]


@_jit
def _drop_all_edges(j, ids, nbr, age, deg, dirty, dlog, elog, ctr):
    while deg[j] > 0:
        m = nbr[j, deg[j] - 1]
        _drop_half(j, m, nbr, age, deg)
        _drop_half(m, j, nbr, age, deg)
        _log_edge(j, m, ids, elog, ctr)
        _mark(m, ids, dirty, dlog, ctr)


@_jit
def _remove_neuron_of(a, j):
    _remove_neuron(j, a.W, a.H, a.ids, a.nbr, a.age, a.deg, a.id_slot, a.dirty, a.edirty, a.rlog,
                   a.ctr, a.gh, a.gnext, a.gprev, a.gcell, a.par[P_HINV])


@_jit
def apply(removed, up_ids, up_W, up_H, rm_edges, edges, edge_ages, a):
    """Replay a change set onto the map ``a``: remove neurons, upsert rows, delete removed
    edges, upsert edges."""
    for t in range(removed.shape[0]):
        rid = removed[t]
        if rid < 0 or rid >= a.id_slot.shape[0] or a.id_slot[rid] < 0:
            continue
        j = a.id_slot[rid]
        _drop_all_edges(j, a.ids, a.nbr, a.age, a.deg, a.dirty, a.dlog, a.elog, a.ctr)
        _remove_neuron_of(a, j)
    _upsert_rows(a, up_ids, up_W, up_H)
    _drop_edges(a, rm_edges)
    _upsert_edges(a, edges, edge_ages)


@_jit
def _upsert_rows(a, up_ids, up_W, up_H):
    W, ids, id_slot, ctr = a.W, a.ids, a.id_slot, a.ctr
    use_grid = ctr[C_USE_GRID] == 1
    hinv = a.par[P_HINV]
    tmp = np.empty(W.shape[1], np.int64)
    for t in range(up_ids.shape[0]):
        uid = up_ids[t]
        j = id_slot[uid]
        fresh = j < 0
        if fresh:
            j = ctr[C_N]
            ctr[C_N] = j + 1
            ids[j] = uid
            id_slot[uid] = j
            a.deg[j] = 0
            a.dirty[j] = 0
            a.edirty[j] = 0
        W[j] = up_W[t]
        a.H[j] = up_H[t]
        if use_grid:
            if fresh:
                _grid_insert(j, W, a.gh, a.gnext, a.gprev, a.gcell, hinv)
            else:
                _grid_update(j, W, a.gh, a.gnext, a.gprev, a.gcell, hinv, tmp)
        _mark(j, ids, a.dirty, a.dlog, ctr)


@_jit
def _drop_edges(a, rm_edges):
    nbr, age, deg, id_slot = a.nbr, a.age, a.deg, a.id_slot
    for t in range(rm_edges.shape[0]):
        p, q = rm_edges[t, 0], rm_edges[t, 1]
        if p >= id_slot.shape[0] or q >= id_slot.shape[0]:
            continue
        u = id_slot[p]
        v = id_slot[q]
        if u >= 0 and v >= 0 and _find(nbr, deg, u, v) >= 0:
            _drop_half(u, v, nbr, age, deg)
            _drop_half(v, u, nbr, age, deg)
            _log_edge(u, v, a.ids, a.elog, a.ctr)
            _mark(u, a.ids, a.dirty, a.dlog, a.ctr)
            _mark(v, a.ids, a.dirty, a.dlog, a.ctr)
            a.edirty[u] = 1


@_jit
def _upsert_edges(a, edges, edge_ages):
    nbr, age, deg, id_slot = a.nbr, a.age, a.deg, a.id_slot
    for t in range(edges.shape[0]):
        u = id_slot[edges[t, 0]]
        v = id_slot[edges[t, 1]]
        k = _find(nbr, deg, u, v)
        if k < 0:
            _add_edge(u, v, nbr, age, deg)
            k = deg[u] - 1
        age[u, k] = edge_ages[t]
        age[v, _find(nbr, deg, v, u)] = edge_ages[t]
        _mark(u, a.ids, a.dirty, a.dlog, a.ctr)
        _mark(v, a.ids, a.dirty, a.dlog, a.ctr)
        a.edirty[u] = 1
        a.edirty[v] = 1


# ------------------------------------------------------------------ the map's arrays, as one record
class GWRArrays(NamedTuple):
    """Every array of one map (the layout in the module's docstring), passed whole to the
    kernels below. Per-neuron arrays (first axis: the slot) are listed in :data:`PER_NEURON`
    with the value a fresh slot holds; adding one is one field here and one entry there."""

    W: np.ndarray
    H: np.ndarray
    ids: np.ndarray
    nbr: np.ndarray
    age: np.ndarray
    deg: np.ndarray
    dirty: np.ndarray
    edirty: np.ndarray
    gnext: np.ndarray
    gprev: np.ndarray
    gcell: np.ndarray
    gh: np.ndarray
    id_slot: np.ndarray
    dlog: np.ndarray
    rlog: np.ndarray
    elog: np.ndarray
    ctr: np.ndarray
    par: np.ndarray
    offs: np.ndarray
    offs_lb: np.ndarray

    @classmethod
    def empty(cls, dim: int, cap: int, par: np.ndarray) -> "GWRArrays":
        """A map of ``cap`` free slots for ``dim``-dimensional weights."""
        offs, offs_lb = search_offsets(dim)
        per = {name: np.full((cap, *shape(dim)), fill, dtype)
               for name, (dtype, fill, shape) in PER_NEURON.items()}
        return cls(**per, gh=np.full(64, -1, np.int32), id_slot=np.full(64, -1, np.int32),
                   dlog=np.zeros(256, np.int64), rlog=np.zeros(256, np.int64),
                   elog=np.zeros((256, 2), np.int64), ctr=np.zeros(7, np.int64), par=par,
                   offs=offs, offs_lb=offs_lb)

    def resized(self, cap: int, n: int) -> "GWRArrays":
        """The same map with ``cap`` slots (its ``n`` neurons kept; the grid chains reset)."""
        def grow(name):
            dtype, fill, _ = PER_NEURON[name]
            a = getattr(self, name)
            b = np.full((cap,) + a.shape[1:], fill, dtype)
            b[:n] = a[:n]
            return b
        chains = ("gnext", "gprev")  # rebuilt with the grid
        return self._replace(**{name: grow(name) for name in PER_NEURON if name not in chains},
                             **{name: np.full(cap, -1, np.int32) for name in chains})

    @property
    def nbytes(self) -> int:
        return sum(a.nbytes for a in self)


# per-neuron arrays: name -> (dtype, the value of a free slot, the shape after the slot axis)
PER_NEURON = {
    "W": (np.float64, 0.0, lambda dim: (dim,)),
    "H": (np.float64, 0.0, lambda dim: ()),
    "ids": (np.int64, 0, lambda dim: ()),
    "nbr": (np.int32, -1, lambda dim: (8,)),
    "age": (np.int32, 0, lambda dim: (8,)),
    "deg": (np.int32, 0, lambda dim: ()),
    "dirty": (np.uint8, 0, lambda dim: ()),
    "edirty": (np.uint8, 0, lambda dim: ()),
    "gnext": (np.int32, -1, lambda dim: ()),
    "gprev": (np.int32, -1, lambda dim: ()),
    "gcell": (np.int64, 0, lambda dim: (dim,)),
}


@_jit
def train_map(X, order, start, a):
    """:func:`train` on a map's record."""
    return train(X, order, start, a.W, a.H, a.ids, a.nbr, a.age, a.deg, a.id_slot, a.dirty,
                 a.edirty, a.dlog, a.rlog, a.elog, a.ctr, a.par, a.gh, a.gnext, a.gprev, a.gcell,
                 a.offs, a.offs_lb)


@_jit
def bmu_rows_map(X, a, out_slot, out_d2):
    """:func:`bmu_rows` on a map's record."""
    bmu_rows(X, a.W, a.ctr, a.par, a.gh, a.gnext, a.gcell, a.offs, a.offs_lb, out_slot, out_d2)


@_jit
def bmu_batch_map(X, a, out_slot, out_d2):
    """:func:`bmu_batch` on a map's record (rows split across the cores)."""
    bmu_batch(X, a.W, a.ctr, a.par, a.gh, a.gnext, a.gcell, a.offs, a.offs_lb, out_slot, out_d2)


@_jit
def grid_rebuild_map(n, a):
    """:func:`grid_rebuild` on a map's record."""
    grid_rebuild(n, a.W, a.gh, a.gnext, a.gprev, a.gcell, a.par[P_HINV])


@_jit
def drain_map(dcount, a):
    """:func:`drain` on a map's record."""
    return drain(a.dlog, dcount, a.ids, a.nbr, a.age, a.deg, a.id_slot, a.dirty, a.edirty)


def search_offsets(dim: int, max_cells: int = 1000) -> tuple[np.ndarray, np.ndarray]:
    """Cell offsets of the search table for ``dim``, with their distance lower bounds (cells^2)."""
    radius = 1
    while (2 * radius + 3) ** dim <= max_cells:
        radius += 1
    axes = [np.arange(-radius, radius + 1)] * dim
    offs = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)
    lb = (np.maximum(np.abs(offs) - 1, 0) ** 2).sum(axis=1).astype(np.float64)
    order = np.lexsort((np.abs(offs).sum(axis=1), lb))
    return np.ascontiguousarray(offs[order], dtype=np.int64), lb[order]
