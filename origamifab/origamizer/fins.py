"""The fins' middles in the exact folded form (folded_form.fold_exact): every edge tuck's middle,
between its two crimped ends, held flat in the plane bisecting the mesh's dihedral angle at its
edge, or turned from it about the edge (by AUTO_TURNS where that plane runs in front of the
surface at an end, by fold_exact's fallbacks where a tuck next to it does not fold). Holding
the fins cuts the tucks into one small group of points per vertex tuck.

Place in the pipeline: built once per fold (Fins), asked for positions with and without turns.
"""

from __future__ import annotations

import numpy as np

from ..mesh.polymesh import PolyMesh
from ..pattern.crease_pattern import CreasePattern, FaceCorners, face_corners
from .rowwise import row_dots, row_lengths
from .tuck_bounds import ScaledSurface, clear_fans, edge_faces


FIN_CLEARANCE = 0.05  # a fin between two faces turns only while this far behind both (a sine)
AUTO_TURNS = (0.0, 0.15, -0.15, 0.3, -0.3, 0.45, -0.45, 0.6, -0.6)  # tried for a fin in front of its ends' fans


def _turned_within(inward: np.ndarray, under: np.ndarray, turn: float, planes: np.ndarray | None) -> np.ndarray:
    """The unit direction `inward` turned towards `under` (both at right angles to a fin's edge) by
    `turn` radians; where planes (outward normals of the two faces a fin lies between) is given,
    by as much of the turn as keeps it FIN_CLEARANCE (a sine) behind both (bisection)."""
    def direction(t: float) -> np.ndarray:
        d = np.cos(t) * inward + np.sin(t) * under
        return d / np.linalg.norm(d)

    def clear(t: float) -> bool:
        return planes is None or bool((planes @ direction(t) < -FIN_CLEARANCE).all())

    if clear(turn):
        return direction(turn)
    low, high = 0.0, turn
    for _ in range(30):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if clear(mid) else (low, mid)
    return direction(low) if clear(low) else inward


def _unit(v: np.ndarray) -> np.ndarray:
    """Each row divided by its length (np.linalg.norm's, bit for bit)."""
    return v / row_lengths(v)[:, None]


class Fins:
    """Exact folded positions of the middle of every fin: an edge-tuck face hinged on its mesh edge
    (a side whose two corners are on that edge's ends) none of whose other corners is in a vertex
    tuck — after add_crimps, the part of the fin between its two crimped ends. It hangs as a flat
    fin in the plane bisecting the mesh's dihedral angle at the edge (behind the face on a
    boundary edge), like crease's approximate form; holding it there leaves each vertex's tuck to
    be solved on its own. A fin on the disk's boundary (on a boundary edge, or on one copy of a
    cut edge: its far side is on the sheet's outline) is keyed (mesh edge, its face), any other
    fin (mesh edge, the first face on the edge). A fin between two faces whose points, held in
    the bisecting plane, are in front of the surface around the nearer end of their edge (where
    below all of that fan is below the surface: clear_fans; _Fin.front) takes the first of
    AUTO_TURNS that clears them all (where none does, it stays in the plane). Built once per
    fold from the pattern, the classes, which are held (fixed_cls) and their positions X, and the
    scaled surface (its edge: the mesh's mean edge length, scaled), and face_corners(cp.faces)
    where the caller has them;
    edge_of: the key of every free class of every fin on a mesh edge; boundary: the keys of the
    fins on the disk's boundary."""

    def __init__(self, cp: CreasePattern, mesh: PolyMesh, cls: np.ndarray, fixed_cls: np.ndarray,
                 X: np.ndarray, surface: ScaledSurface, corners: FaceCorners | None = None) -> None:
        ends = np.sort(cls[np.asarray(cp.edges, dtype=np.int64)[np.asarray(cp.assignment) == "B"]], axis=1)
        outline = set(map(tuple, ends.tolist()))
        fc = face_corners(cp.faces) if corners is None else corners
        kind, element = np.array(cp.face_kind, dtype=object), cp.element_array()
        corner_cls, next_cls = cls[fc.vertex], cls[fc.following]
        sides = np.sort(np.stack([corner_cls, next_cls], axis=1), axis=1)  # each corner's side, as classes
        on_surface = np.repeat(kind == "surface", fc.size)
        face_of_side = dict(zip(map(tuple, sides[on_surface].tolist()), element[fc.face[on_surface]].tolist()))
        normals = surface.normals
        on_edge = edge_faces(mesh)
        fans, convex = clear_fans(mesh, normals, float(cp.mesh_scale), surface.axis)
        self.tol = 1e-9 * surface.edge  # a fin's point this close to a plane is behind it
        centres = [mesh.vertices[list(face)].mean(axis=0) * float(cp.mesh_scale) for face in mesh.faces]
        # the edge-tuck faces hinged on a side with both corners held, none of whose free corners
        # is in a vertex tuck (not a fin's middle); the first such side of each
        in_vertex_tuck = np.zeros(len(cls), dtype=bool)
        in_vertex_tuck[corner_cls[np.repeat(kind == "vertex-tuck", fc.size)]] = True
        tucked = np.add.reduceat(in_vertex_tuck[corner_cls] & ~fixed_cls[corner_cls], fc.first) > 0
        known = np.array([e is not None for e in cp.face_element], dtype=bool)
        on_mesh_edge = (element < 0) | np.isin(element, np.fromiter(on_edge, dtype=np.int64, count=len(on_edge)))
        fin_face = (kind == "edge-tuck") & known & on_mesh_edge & ~tucked
        hinged = np.flatnonzero(fin_face[fc.face] & fixed_cls[corner_cls] & fixed_cls[next_cls])
        face, first = np.unique(fc.face[hinged], return_index=True)
        hinge = hinged[first]
        side = sides[hinge]
        # the way into the tuck, square to the hinge: behind a diagonal's face, between an edge's
        # faces (none for a diagonal whose face is not found, or where that way runs along the edge)
        diagonal = element[face] < 0  # on the diagonal of a face that solve triangulated
        summed = {k: -normals[faces].sum(axis=0) for k, faces in on_edge.items()}
        below = [face_of_side.get(s) if d else k for s, d, k in zip(map(tuple, side.tolist()), diagonal.tolist(),
                                                                      element[face].tolist())]
        inward = np.array([np.zeros(3) if k is None else -normals[k] if d else summed[k]
                           for k, d in zip(below, diagonal.tolist())]).reshape(-1, 3)
        A = X[corner_cls[hinge]]
        e = _unit(X[next_cls[hinge]] - A)
        inward = inward - row_dots(inward, e)[:, None] * e
        keep = row_lengths(inward) >= 1e-12
        face, hinge, side, A, e, diagonal = face[keep], hinge[keep], side[keep], A[keep], e[keep], diagonal[keep]
        inward = _unit(inward[keep])
        a, el = fc.vertex[hinge], element[face]
        ecp = _unit(cp.vertices[fc.following[hinge]] - cp.vertices[a])
        # every corner of those faces: its class, how far along the hinge and off it on the sheet
        size = fc.size[face]
        at = np.repeat(np.arange(len(face)), size)
        corner = np.repeat(fc.first[face] - np.cumsum(size) + size, size) + np.arange(int(size.sum()))
        p = cp.vertices[fc.vertex[corner]] - cp.vertices[a][at]
        off = np.abs(p[:, 0] * ecp[at, 1] - p[:, 1] * ecp[at, 0])
        bounds = np.cumsum(size)[:-1]
        classes, offs = np.split(corner_cls[corner], bounds), np.split(off, bounds)
        alongs = [q @ u for q, u in zip(np.split(p, bounds), ecp)]  # each face's own product (BLAS's sums)
        d = diagonal[at]
        along = np.concatenate(alongs)[d] if d.any() else np.zeros(0)
        self.diagonal: dict[int, np.ndarray] = dict(zip(  # the fins on the diagonals of triangulated faces
            corner_cls[corner][d].tolist(), A[at][d] + along[:, None] * e[at][d] + off[d][:, None] * inward[at][d]))
        self.edge_of: dict[int, tuple[int, int]] = {}
        self.boundary: set[tuple[int, int]] = set()
        faces_of: dict[tuple[int, int], list] = {}  # key -> (A, e, inward, under, points) of each of its faces
        fin = np.flatnonzero(~diagonal)
        own = [on_edge[k][0] if len(on_edge[k]) == 1 else face_of_side.get(s, on_edge[k][0])
               for k, s in zip(el[fin].tolist(), map(tuple, side[fin].tolist()))]
        under = np.array([centres[o] for o in own]).reshape(-1, 3) - A[fin]
        under = _unit(under - row_dots(under, e[fin])[:, None] * e[fin])
        for j, k in enumerate(fin.tolist()):
            key = (int(el[k]), int(own[j]))
            faces_of.setdefault(key, []).append((A[k], e[k], inward[k], under[j], (classes[k], alongs[k], offs[k])))
            self.edge_of.update((c, key) for c in classes[k].tolist() if not fixed_cls[c])
            if len(on_edge[key[0]]) == 1 or tuple(side[k].tolist()) in outline:
                self.boundary.add(key)
        self.fins: dict[tuple[int, int], _Fin] = {}
        for key, faces in faces_of.items():
            ends = mesh.edges[key[0]]
            between = normals[on_edge[key[0]]] if len(on_edge[key[0]]) > 1 else None
            self.fins[key] = _Fin(faces, between, [int(v) if fans[v] else -1 for v in ends], convex[ends], surface)
        between_two = [fin for fin in self.fins.values() if fin.between is not None]
        for fin, front in zip(between_two, _unturned_fronts(between_two, surface).tolist()):
            fin._front[0.0] = front
        self.auto: dict[tuple[int, int], float] = {}  # the turn each fin takes by itself
        for key, fin in self.fins.items():
            self.auto[key] = 0.0
            if fin.between is not None and fin.front(0.0) > self.tol:
                self.auto[key] = next((t for t in AUTO_TURNS[1:] if fin.front(t) <= self.tol), 0.0)

    def positions(self, turns: dict[tuple[int, int], float] | None = None,
                  unclear: set[tuple[int, int]] | None = None) -> dict[int, np.ndarray]:
        """{class: position} of every fin, each with its automatic turn; with turns ({key:
        angle}), of only those fins, turned from the bisecting plane towards their face (negative:
        away from it) by the angle: a fin between two faces (a cut edge's too) at most as far as it
        stays behind both (by FIN_CLEARANCE, as a sine). unclear gets the keys of those turned fins
        further in front of the surface at their ends than with their automatic turn."""
        if not turns:
            out = dict(self.diagonal)
            for key, fin in self.fins.items():
                out.update(fin.positions(self.auto[key]))
            return out
        out = {}
        for key, turn in turns.items():
            fin, auto = self.fins[key], self.auto[key]
            if unclear is not None and fin.front(turn) > max(fin.front(auto), self.tol):
                unclear.add(key)
            out.update(fin.positions(turn))
        return out


class _Fin:
    """One fin's faces as Fins places them: each (A, e, inward, under, (classes, along,
    off)), turned about its edge by a turn (towards `under`, within the two faces' planes
    `between`, see _turned_within), and how far it then is in front of the surface at its edge's
    ends (ends: those mesh vertices, -1 where below the fan is not below the surface,
    clear_fans; convex: which are locally convex)."""

    def __init__(self, faces: list, between: np.ndarray | None, ends: list[int], convex: np.ndarray,
                 surface: "ScaledSurface"):
        self.faces, self.between, self.ends, self.convex, self.surface = faces, between, ends, convex, surface
        self._front: dict[float, float] = {}

    def positions(self, turn: float) -> dict[int, np.ndarray]:
        """{class: position} of its points, turned by `turn`."""
        return {c: x for cs, X, _ in self.placed(turn) for c, x in zip(cs.tolist(), X)}

    def placed(self, turn: float) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """(classes, positions, offsets from the edge) of each face, turned by `turn`."""
        out = []
        for A, e, inward, under, (c, along, off) in self.faces:
            d = _turned_within(inward, under, turn, self.between) if turn else inward
            out.append((c, A + along[:, None] * e + off[:, None] * d, off))
        return out

    def front(self, turn: float) -> float:
        """How far the fin turned by `turn` is in front of the surface around the nearer end of its
        edge: the largest n.X - c over its points off the edge, over every face around a convex
        end, over the faces over the point at a saddle (ScaledSurface.over); negative behind
        them all (-inf where neither end's fan is clear)."""
        if turn not in self._front:
            S = self.surface
            P = np.concatenate([X[off > 0] for _, X, off in self.placed(turn)])
            at = S.vertices[[max(v, 0) for v in self.ends]]
            nearer = np.argmin(np.linalg.norm(P[:, None, :] - at[None], axis=2), axis=1)
            worst = -np.inf
            for k, v in enumerate(self.ends):
                mine = P[nearer == k]
                if v < 0 or not len(mine):
                    continue
                if self.convex[k]:
                    fan = S.fans[v][0]
                    worst = max(worst, float((mine @ S.normals[fan].T - S.offsets[fan]).max()))
                else:
                    worst = max(worst, float(S.front_over(v, mine).max()))
            self._front[turn] = worst
        return self._front[turn]


def _unturned_fronts(fins: list[_Fin], surface: ScaledSurface) -> np.ndarray:
    """_Fin.front(0.0) of each of `fins`, all at once: their points (placed as _Fin.placed does,
    the same arithmetic) grouped by the mesh vertex nearer each, one plane test per vertex rather
    than per fin end (the bunny's 593 fins: 0.2 -> 0.03 s); the same values to rounding (the
    products with the planes grouped otherwise: in the bunny's fold, bit for bit)."""
    faces = [(k, face) for k, fin in enumerate(fins) for face in fin.faces]
    if not faces:
        return np.zeros(0)
    count = np.array([len(off) for _, (_, _, _, _, (_, _, off)) in faces])
    at_face = np.repeat(np.arange(len(faces)), count)
    A, e, inward = (np.array([face[j] for _, face in faces])[at_face] for j in range(3))
    along = np.concatenate([face[4][1] for _, face in faces])
    off = np.concatenate([face[4][2] for _, face in faces])
    P = A + along[:, None] * e + off[:, None] * inward
    owner = np.array([k for k, _ in faces])[at_face]
    P, owner = P[off > 0], owner[off > 0]
    ends = np.array([fin.ends for fin in fins], dtype=np.int64)
    convex = np.array([fin.convex for fin in fins], dtype=bool)
    at = surface.vertices[np.maximum(ends, 0)][owner]  # (points, 2, 3): the ends of each point's edge
    nearer = np.argmin(np.linalg.norm(P[:, None, :] - at, axis=2), axis=1)
    vertex, is_convex = ends[owner, nearer], convex[owner, nearer]
    worst = np.full(len(fins), -np.inf)
    for v in np.unique(vertex[vertex >= 0]).tolist():
        mine = np.flatnonzero(vertex == v)
        if is_convex[mine[0]]:
            fan = surface.fans[v][0]
            h = (P[mine] @ surface.normals[fan].T - surface.offsets[fan]).max(axis=1)
        else:
            h = surface.front_over(v, P[mine])
        np.maximum.at(worst, owner[mine], h)
    return worst
