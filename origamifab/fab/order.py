"""Stroke order and direction that keep air travel short (plan stage, after dashes).

The problem is an open travelling-salesman path over strokes that may each be run either way,
starting from where the tool is. We build two tours and keep the shorter: nearest neighbour
(nearest free stroke end, found with a KD-tree over all stroke ends, the stroke reversed when its
far end is nearer) and greedy matching (the closest pairs of stroke ends joined first, never
closing a loop, the fragments then chained nearest first). The tour is then improved by two
local searches restricted to the K nearest stroke ends of each end:

- 2-opt: reverse a run of strokes (order and direction), which replaces the two connections at
  its ends;
- Or-opt: move a run of one to three strokes elsewhere in the tour, either way round.

Both repeat until no move shortens the tour; then, while the effort budget lasts, an iterated
local search kicks the tour (a double bridge: two neighbouring runs swapped), descends again and
keeps the result only when it is shorter. The budget counts work (strokes looked at, tours
copied), not seconds, so the same strokes always get the same order, however busy the machine.
"""

from __future__ import annotations

import math
import random
from collections import deque
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

EFFORT = 100_000  # the improvement's work at most (Effort's units): about 0.5 s on a 2-core machine


@dataclass
class Effort:
    """What is left of a search's work budget, in stroke visits: a local-search step costs one,
    a kick the tour's length (it copies and measures the tour)."""

    left: int

    def spend(self, units: int) -> bool:
        """Take `units` off; True while the budget is not used up."""
        self.left -= units
        return self.left > 0


@dataclass
class Ordering:
    """A tour: stroke indices in run order and whether each is run reversed."""

    order: list[int]
    reversed: list[bool]

    def apply(self, strokes: list[np.ndarray]) -> list[np.ndarray]:
        return [strokes[k][::-1] if r else strokes[k] for k, r in zip(self.order, self.reversed)]


def travel_length(strokes: list[np.ndarray], start: np.ndarray | None = None) -> float:
    """Tool-up length of running `strokes` in the given order from `start` (mm)."""
    total = 0.0
    here = None if start is None else np.asarray(start, float)
    for s in strokes:
        if here is not None:
            total += float(np.hypot(*(s[0] - here)))
        here = s[-1]
    return total


def greedy(ends: list[tuple[float, float]], start: tuple[float, float]) -> tuple[list[int], list[int]]:
    """Nearest-neighbour tour over strokes whose ends are ends[2k], ends[2k+1]."""
    n = len(ends) // 2
    used = [False] * n
    order: list[int] = []
    rev: list[int] = []
    alive = np.arange(2 * n)
    tree = cKDTree(np.asarray(ends))
    dead_since_build = 0
    here = start
    for _ in range(n):
        if dead_since_build > max(64, len(alive) // 2):
            alive = np.array([q for q in alive if not used[q // 2]])
            tree = cKDTree(np.asarray(ends)[alive])
            dead_since_build = 0
        k = 8
        pick = -1
        while pick < 0:
            kk = min(k, len(alive))
            _, idx = tree.query(here, k=kk)
            for q in np.atleast_1d(idx):
                q = int(alive[q])
                if not used[q // 2]:
                    pick = q
                    break
            if pick < 0:
                if kk == len(alive):
                    raise AssertionError("no free stroke left")  # cannot happen: n iterations
                k *= 4
        stroke, end = pick // 2, pick % 2
        used[stroke] = True
        dead_since_build += 2
        order.append(stroke)
        rev.append(end)  # entering at end 1 means running it reversed
        here = ends[2 * stroke + (1 - end)]
    return order, rev


def greedy_edge(ends: list[tuple[float, float]], start: tuple[float, float],
                k: int = 8) -> tuple[list[int], list[int]]:
    """Greedy-matching tour: join the closest pairs of stroke ends first (each end joined at
    most once, never closing a loop), then chain the fragments from `start`, nearest first."""
    n = len(ends) // 2
    pts = np.asarray(ends + [start])
    S = 2 * n  # the start point is node S, joined at most once
    tree = cKDTree(pts)
    kk = min(k + 1, len(pts))
    dist, idx = tree.query(pts, k=kk)
    dist, idx = np.atleast_2d(dist), np.atleast_2d(idx)
    p_ids = np.repeat(np.arange(len(pts)), kk)
    q_ids = idx.ravel()
    d = dist.ravel()
    keep = (p_ids < q_ids) & ((p_ids // 2 != q_ids // 2) | (q_ids == S))
    cand = np.argsort(d[keep], kind="stable")
    P, Q = p_ids[keep][cand], q_ids[keep][cand]
    parent = list(range(n + 1))  # strokes 0..n-1 and the start n

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    link = [-1] * (2 * n + 1)
    for p, q in zip(P.tolist(), Q.tolist()):
        if link[p] != -1 or link[q] != -1:
            continue
        a, b = find(p // 2 if p < S else n), find(q // 2 if q < S else n)
        if a == b:
            continue
        parent[a] = b
        link[p], link[q] = q, p
    order: list[int] = []
    rev: list[int] = []
    used = [False] * n

    def follow(q: int) -> int:
        """Run the fragment entered at endpoint q; returns the endpoint it leaves by."""
        while True:
            stroke = q // 2
            used[stroke] = True
            order.append(stroke)
            rev.append(q % 2)
            out = q ^ 1
            nxt = link[out]
            if nxt == -1 or nxt == S:
                return out
            q = nxt

    here = start
    if link[S] != -1:
        here = ends[follow(link[S])]
    terminals = np.array([q for q in range(2 * n) if link[q] == -1], dtype=np.int64)
    if len(terminals):
        ttree = cKDTree(pts[terminals])
        while len(order) < n:
            kq = 8
            pick = -1
            while pick < 0:
                kq = min(kq, len(terminals))
                _, hits = ttree.query(here, k=kq)
                for h in np.atleast_1d(hits):
                    q = int(terminals[h])
                    if not used[q // 2]:
                        pick = q
                        break
                if pick < 0:
                    if kq == len(terminals):
                        break
                    kq *= 4
            if pick < 0:
                break
            here = ends[follow(pick)]
    if len(order) != n:  # cannot happen: every fragment has two free terminals
        raise AssertionError("greedy matching lost strokes")
    return order, rev


class _Tour:
    """Mutable tour with positions, for the local searches."""

    def __init__(self, ends, start, order, rev, nbrs, start_nbrs):
        self.p = ends
        self.start = start
        self.seq = list(order)
        self.rev = list(rev)
        self.n = len(order)
        self.pos = [0] * self.n
        for t, k in enumerate(self.seq):
            self.pos[k] = t
        self.nbrs = nbrs
        self.start_nbrs = start_nbrs

    # endpoint ids of the stroke at position t: S enters, E leaves
    def S(self, t: int) -> int:
        return 2 * self.seq[t] + self.rev[t]

    def E(self, t: int) -> int:
        return 2 * self.seq[t] + 1 - self.rev[t]

    def pt_E(self, t: int) -> tuple[float, float]:
        return self.start if t < 0 else self.p[self.E(t)]

    def pt_S(self, t: int) -> tuple[float, float] | None:
        return None if t >= self.n else self.p[self.S(t)]

    @staticmethod
    def d(a, b) -> float:
        if a is None or b is None:
            return 0.0
        return math.hypot(a[0] - b[0], a[1] - b[1])

    def length(self) -> float:
        return _length(self.p, self.start, self.seq, self.rev)

    # ---- 2-opt
    def reverse_delta(self, a: int, b: int) -> float:
        P, N = self.pt_E(a - 1), self.pt_S(b + 1)
        Sa, Eb = self.pt_S(a), self.pt_E(b)
        return self.d(P, Eb) + self.d(Sa, N) - self.d(P, Sa) - self.d(Eb, N)

    def reverse(self, a: int, b: int) -> None:
        self.seq[a:b + 1] = self.seq[a:b + 1][::-1]
        self.rev[a:b + 1] = [1 - r for r in self.rev[a:b + 1][::-1]]
        for t in range(a, b + 1):
            self.pos[self.seq[t]] = t

    def kick(self, a: int, b: int, c: int) -> None:
        """Double bridge: swap the runs [a, b) and [b, c)."""
        self.seq[a:c] = self.seq[b:c] + self.seq[a:b]
        self.rev[a:c] = self.rev[b:c] + self.rev[a:b]
        for t in range(a, c):
            self.pos[self.seq[t]] = t

    def where(self, q: int) -> tuple[int, bool]:
        """Position of endpoint q's stroke, and whether q is that stroke's leaving end E."""
        t = self.pos[q // 2]
        return t, (q % 2) == (1 - self.rev[t])

    def two_opt_at(self, i: int) -> tuple[int, int] | None:
        """Try the moves that give the stroke at position i a new predecessor connection; returns
        the reversed run (a, b) or None."""
        # E-type point before i (or the start): partner E[t]
        cands = self.start_nbrs if i == 0 else self.nbrs[self.E(i - 1)]
        for q in cands:
            t, is_e = self.where(q)
            if not is_e:
                continue
            if t >= i:
                a, b = i, t
            elif t < i - 1:
                a, b = t + 1, i - 1
            else:
                continue
            if self.reverse_delta(a, b) < -1e-9:
                self.reverse(a, b)
                return a, b
        # S-type point of i: partner S[t]
        for q in self.nbrs[self.S(i)]:
            t, is_e = self.where(q)
            if is_e:
                continue
            if t > i:
                a, b = i, t - 1
            elif t < i:
                a, b = t, i - 1
            else:
                continue
            if self.reverse_delta(a, b) < -1e-9:
                self.reverse(a, b)
                return a, b
        return None

    # ---- Or-opt
    def or_opt_at(self, i: int, L: int) -> tuple[int, int] | None:
        """Try moving the run of L strokes at position i elsewhere; returns the span of
        positions that changed, or None."""
        j = i + L - 1
        if j >= self.n:
            return None
        P, N = self.pt_E(i - 1), self.pt_S(j + 1)
        Si, Ej = self.pt_S(i), self.pt_E(j)
        gain = self.d(P, Si) + self.d(Ej, N) - self.d(P, N)
        if gain <= 1e-9:
            return None
        best = (-1e-9, None, False)
        cand_p: set[int] = set()
        for q in self.nbrs[self.S(i)] + self.nbrs[self.E(j)]:
            t, is_e = self.where(q)
            cand_p.add(t if is_e else t - 1)
        cand_p.add(-1)
        for p in cand_p:
            if i - 1 <= p <= j:
                continue
            Ep, Sn = self.pt_E(p), self.pt_S(p + 1)
            base = self.d(Ep, Sn)
            fwd = self.d(Ep, Si) + self.d(Ej, Sn) - base - gain
            bwd = self.d(Ep, Ej) + self.d(Si, Sn) - base - gain
            if fwd < best[0]:
                best = (fwd, p, False)
            if bwd < best[0]:
                best = (bwd, p, True)
        if best[1] is None:
            return None
        _, p, flip = best
        seg_s, seg_r = self.seq[i:j + 1], self.rev[i:j + 1]
        if flip:
            seg_s, seg_r = seg_s[::-1], [1 - r for r in seg_r[::-1]]
        rest_s = self.seq[:i] + self.seq[j + 1:]
        rest_r = self.rev[:i] + self.rev[j + 1:]
        at = p + 1 if p < i else p + 1 - L  # insertion index in `rest`
        self.seq = rest_s[:at] + seg_s + rest_s[at:]
        self.rev = rest_r[:at] + seg_r + rest_r[at:]
        lo, hi = min(i, at), max(j, at + L - 1)
        for t in range(lo, hi + 1):
            self.pos[self.seq[t]] = t
        return lo, hi


def _descend(tour: "_Tour", start_with: list[int], effort: Effort) -> int:
    """Apply improving 2-opt / Or-opt moves until none is left around the queued strokes (a
    work queue: "don't look" bits for the others) or the effort is spent; returns the number of
    moves."""
    n = tour.n
    queue = deque(start_with)
    queued = [False] * n
    for k in start_with:
        queued[k] = True
    moves = 0
    while queue and effort.spend(1):
        k = queue.popleft()
        queued[k] = False
        i = tour.pos[k]
        span = tour.two_opt_at(i)
        for L in (1, 2, 3):
            if span is not None:
                break
            span = tour.or_opt_at(tour.pos[k], L)
        if span is None:
            continue
        moves += 1
        a, b = span
        for t in (a - 1, a, b, b + 1, i - 1, i, i + 1):
            if 0 <= t < n and not queued[tour.seq[t]]:
                queued[tour.seq[t]] = True
                queue.append(tour.seq[t])
    return moves


def _length(ends, start, order, rev) -> float:
    """Travel of a tour given as stroke order and reversal flags over the stroke ends."""
    here, total = start, 0.0
    for k, r in zip(order, rev):
        a, b = ends[2 * k + r], ends[2 * k + 1 - r]
        total += math.hypot(a[0] - here[0], a[1] - here[1])
        here = b
    return total


def order_strokes(strokes: list[np.ndarray], start=(0.0, 0.0), neighbours: int = 10,
                  effort: int = EFFORT, improve: bool = True, kicks: int = 2) -> Ordering:
    """Order and orient `strokes` (each (k, 2)) for short travel from `start`.

    `effort` bounds the improvement's work (Effort's units); `kicks` x n perturbations are tried
    after the local searches converge (seeded: the same strokes always give the same order); the
    nearest-neighbour tour alone is returned with `improve=False`.
    """
    n = len(strokes)
    if n == 0:
        return Ordering([], [])
    ends: list[tuple[float, float]] = []
    for s in strokes:
        ends.append((float(s[0, 0]), float(s[0, 1])))
        ends.append((float(s[-1, 0]), float(s[-1, 1])))
    start_t = (float(start[0]), float(start[1]))
    order, rev = greedy(ends, start_t)
    if improve and n > 2:
        order2, rev2 = greedy_edge(ends, start_t, neighbours)
        if _length(ends, start_t, order2, rev2) < _length(ends, start_t, order, rev):
            order, rev = order2, rev2
        arr = np.asarray(ends)
        tree = cKDTree(arr)
        k = min(neighbours + 1, 2 * n)
        _, idx = tree.query(arr, k=k)
        nbrs = [[int(q) for q in row if q != r] for r, row in enumerate(np.atleast_2d(idx))]
        _, sidx = tree.query(start_t, k=min(neighbours, 2 * n))
        tour = _Tour(ends, start_t, order, rev, nbrs, [int(q) for q in np.atleast_1d(sidx)])
        work = Effort(effort)
        moves = 1
        while moves and work.left > 0:  # full rounds until one finds nothing
            moves = _descend(tour, list(tour.seq), work)
        # iterated local search: random double-bridge kicks, kept only when the tour gets shorter
        rng = random.Random(20101)
        best = tour.length()
        for _ in range(kicks * n if n >= 8 else 0):
            if not work.spend(n):
                break
            saved = (tour.seq[:], tour.rev[:], tour.pos[:])
            span = max(1, min(30, n // 4))
            a = rng.randrange(0, n - 2)
            b = min(n - 1, a + rng.randint(1, span))
            c = min(n, b + rng.randint(1, span))
            tour.kick(a, b, c)
            touched = {t for t in (a - 1, a, b - 1, b, c - 1, c) if 0 <= t < n}
            _descend(tour, [tour.seq[t] for t in touched], work)
            now = tour.length()
            if now < best - 1e-9:
                best = now
            else:
                tour.seq, tour.rev, tour.pos = saved
        order, rev = tour.seq, tour.rev
    return Ordering(list(order), [bool(r) for r in rev])
