"""Merge the creases of one pass into long strokes (plan stage, before dashes and ordering).

Creases that meet end to end become one polyline: at a vertex the straightest pairs of the
pass's edges are joined when they are collinear (turn below `straight`); at a vertex where only
two edges of the pass meet they are joined when the turn stays below `bend` (a gently bent crease
line). The result is chains of vertex indices, so that later steps still know which points are
crease intersections.
"""

from __future__ import annotations

import math

import numpy as np


def merge_edges(vertices: np.ndarray, edges: np.ndarray, straight: float = 1e-3,
                bend: float = math.radians(60.0)) -> list[list[int]]:
    """Chains of vertex indices covering every edge of `edges` exactly once (closed chains repeat
    their first vertex at the end)."""
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    m = len(edges)
    if m == 0:
        return []
    # incidences: vertex -> list of (edge, end) with end 0 if the edge starts there
    incident: dict[int, list[tuple[int, int]]] = {}
    for e, (a, b) in enumerate(edges):
        incident.setdefault(int(a), []).append((e, 0))
        incident.setdefault(int(b), []).append((e, 1))
    # partner[(e, end)] = (f, end_f): the edge end this one continues into
    partner: dict[tuple[int, int], tuple[int, int]] = {}
    for v, inc in incident.items():
        if len(inc) < 2:
            continue
        dirs = []
        for e, end in inc:
            other = edges[e, 1 - end]
            d = vertices[other] - vertices[v]
            n = float(np.hypot(d[0], d[1]))
            dirs.append(d / n if n > 0 else d)
        limit = bend if len(inc) == 2 else straight
        cands = []
        for i in range(len(inc)):
            for j in range(i + 1, len(inc)):
                cosang = float(np.clip(-np.dot(dirs[i], dirs[j]), -1.0, 1.0))
                turn = math.acos(cosang)  # 0 when the two edges continue straight through v
                if turn <= limit:
                    cands.append((turn, i, j))
        cands.sort()
        used: set[int] = set()
        for _, i, j in cands:
            if i in used or j in used:
                continue
            used.update((i, j))
            partner[inc[i]] = inc[j]
            partner[inc[j]] = inc[i]
    seen = np.zeros(m, dtype=bool)
    chains: list[list[int]] = []

    def walk(e: int, start_end: int) -> list[int]:
        chain = [int(edges[e, start_end])]
        cur, end = e, start_end
        while True:
            seen[cur] = True
            far = 1 - end
            chain.append(int(edges[cur, far]))
            nxt = partner.get((cur, far))
            if nxt is None or seen[nxt[0]]:
                return chain
            cur, end = nxt

    # open chains start at an edge end with no partner
    for e in range(m):
        if seen[e]:
            continue
        for end in (0, 1):
            if (e, end) not in partner:
                chain = walk(e, end)
                chains.append(chain)
                break
    # what is left are closed loops
    for e in range(m):
        if not seen[e]:
            chains.append(walk(e, 0))
    return chains
