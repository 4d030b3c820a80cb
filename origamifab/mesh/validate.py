"""Validation and repair of a loaded mesh (the `load` stage's second half, DESIGN.md).

`validate` takes a PolyMesh as read from a file and returns one the later stages can rely on: one
connected, edge- and vertex-manifold, orientable surface, consistently oriented (outward when
closed), with planar polygons and no unused vertices. What cannot be repaired raises a one-line
UserError that names the element; what can is repaired, silently (orientation) or with a note in
`PolyMesh.warnings` (split polygons, dropped vertices, the kept component).

Checks, in order: faces present, vertex indices in range, finite coordinates, repeated corners
(consecutive repeats are removed with a warning), fewer than 3 distinct vertices, zero area,
duplicate faces, connected components, non-manifold edges, orientability (and orientation
repair), non-manifold vertices, self-crossing polygons, planarity (split), unused vertices.

Tolerances (relative, so a mesh in metres and one in millimetres behave alike):
- zero area: a polygon whose vector area is below ZERO_AREA_TOLERANCE times its longest side
  squared (collinear corners, to about 1e-10 of the side).
- planar: every corner within PLANAR_TOLERANCE times the polygon's diameter (its largest corner
  distance) of the best-fit plane; 1e-4 lets a 100 mm face bow 0.01 mm, far below what paper
  shows, and survives coordinates written with 6 decimals. Others are split into the
  triangulation (by diagonals inside the polygon on its best-fit plane) whose smallest angle is
  largest, so no split makes a sliver when a better one exists.

Indices in messages are 0-based, in the order of the input file. The returned mesh keeps its
faces in file order; where it differs from the file (a split polygon's triangles sit in its
place, another component's faces are gone), `PolyMesh.face_origin` maps each face to the file's.
"""

from __future__ import annotations

from collections import deque
from typing import Literal, Union

import numpy as np

from ..errors import UserError
from .polymesh import PolyMesh
from .topology import Topology, connected_components, face_vector_areas, half_edges

Component = Union[None, Literal["largest"], int]

ZERO_AREA_TOLERANCE = 1e-10
PLANAR_TOLERANCE = 1e-4


def validate(mesh: PolyMesh, component: Component = None, planar_tolerance: float = PLANAR_TOLERANCE) -> PolyMesh:
    """Check and repair `mesh`; return the usable mesh or raise UserError (see module docstring).

    `component`: None requires one connected component; "largest" or an index (0 = the largest,
    then by decreasing face count) keeps that one and drops the rest.
    """
    name = mesh.name or "mesh"
    vertices = mesh.vertices
    warnings = list(mesh.warnings)
    faces = list(mesh.faces)
    # origin[k]: the input file's index of face k, used in messages and kept as face_origin
    origin = list(mesh.face_origin) if mesh.face_origin is not None else list(range(len(faces)))
    if not faces:
        raise UserError(f"{name}: the mesh has no faces; export the mesh's faces, not only its points")
    n = len(vertices)
    for k, face in enumerate(faces):
        bad = [i for i in face if i < 0 or i >= n]
        if bad:
            raise UserError(
                f"{name}: face {origin[k]} refers to vertex {bad[0]} but there are only {n} vertices; fix the face"
            )
    check_finite(vertices, name)
    used_before = _used(faces, n)

    faces = _check_corners(faces, origin, name, warnings)
    _check_zero_area(vertices, faces, origin, name)
    _check_duplicates(faces, origin, name)
    keep = _pick_component(faces, n, component, name, warnings)
    faces = [faces[k] for k in keep]
    origin = [origin[k] for k in keep]
    _check_manifold_edges(faces, n, origin, name)
    faces = _orient(vertices, faces, origin, name)
    _check_manifold_vertices(PolyMesh(vertices, faces), origin, name)
    faces, origin = _split_nonplanar(vertices, faces, origin, planar_tolerance, name, warnings)

    used = _used(faces, n)
    unused_in_file = int(np.count_nonzero(~used_before))
    if unused_in_file:
        warnings.append(f"dropped {unused_in_file} vertices that no face uses")
    if not used.all():
        new_index = np.cumsum(used) - 1
        mapped = new_index.tolist()
        faces = [tuple(mapped[i] for i in f) for f in faces]
        vertices = vertices[used]
    identity = origin == list(range(len(origin)))
    return PolyMesh(
        vertices, faces, name=mesh.name, warnings=tuple(warnings), face_origin=None if identity else origin
    )


def check_finite(vertices: np.ndarray, name: str) -> None:
    """Raise UserError naming the first vertex with a NaN or infinite coordinate."""
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        coords = ", ".join(repr(float(x)) for x in vertices[k])
        raise UserError(f"{name}: vertex {k} has a non-finite coordinate ({coords}); fix or remove it")


def _used(faces: list[tuple[int, ...]], n: int) -> np.ndarray:
    used = np.zeros(n, dtype=bool)
    for face in faces:
        used[list(face)] = True
    return used


def _check_corners(
    faces: list[tuple[int, ...]], origin: list[int], name: str, warnings: list[str]
) -> list[tuple[int, ...]]:
    """Remove consecutive repeated corners; reject faces with < 3 distinct or revisited vertices."""
    fixed = 0
    out = []
    for k, face in enumerate(faces):
        distinct = len(set(face))
        if distinct < 3:
            raise UserError(
                f"{name}: face {origin[k]} has only {distinct} distinct vertices {face}; remove it or fix the face"
            )
        if distinct < len(face):
            compact = [v for i, v in enumerate(face) if v != face[i - 1]]
            if len(compact) != distinct:
                repeated = next(v for v in compact if compact.count(v) > 1)
                raise UserError(
                    f"{name}: face {origin[k]} visits vertex {repeated} twice {face}; split it into simple polygons"
                )
            face = tuple(compact)
            fixed += 1
        out.append(face)
    if fixed:
        warnings.append(f"removed repeated corners from {fixed} faces")
    return out


def _check_zero_area(vertices: np.ndarray, faces: list[tuple[int, ...]], origin: list[int], name: str) -> None:
    he = half_edges(tuple(faces), len(vertices))
    area = np.linalg.norm(face_vector_areas(vertices, he), axis=1)
    side2 = np.einsum("ij,ij->i", *(2 * [vertices[he.he_to] - vertices[he.he_from]]))
    longest2 = np.maximum.reduceat(side2, he.face_start)
    bad = area <= ZERO_AREA_TOLERANCE * longest2
    if bad.any():
        k = int(np.argmax(bad))
        raise UserError(
            f"{name}: face {origin[k]} has zero area (its vertices {faces[k]} are collinear or coincide); remove it"
        )


def _check_duplicates(faces: list[tuple[int, ...]], origin: list[int], name: str) -> None:
    seen: dict[tuple[int, ...], int] = {}
    for k, face in enumerate(faces):
        key = tuple(sorted(face))
        if key in seen:
            raise UserError(
                f"{name}: faces {origin[seen[key]]} and {origin[k]} use the same vertices {faces[seen[key]]}; "
                f"remove one of them"
            )
        seen[key] = k


def _pick_component(
    faces: list[tuple[int, ...]], n: int, component: Component, name: str, warnings: list[str]
) -> list[int]:
    """Indices of the faces to keep: all of a one-piece mesh, or the chosen component's."""
    labels = connected_components(half_edges(tuple(faces), n), len(faces))
    count = int(labels.max()) + 1
    sizes = np.bincount(labels).tolist()
    if component is None:
        if count > 1:
            listed = ", ".join(str(s) for s in sizes[:8]) + (", ..." if count > 8 else "")
            raise UserError(
                f"{name}: the mesh has {count} separate pieces (connected components) of {listed} faces; "
                f"keep one with --component largest or --component N (0 = largest)"
            )
        return list(range(len(faces)))
    index = 0 if component == "largest" else component
    if not isinstance(index, (int, np.integer)) or isinstance(index, bool) or not 0 <= index < count:
        have = "is one piece (component 0)" if count == 1 else f"has {count} (0 to {count - 1}, largest first)"
        raise UserError(f"{name}: component {component!r} does not exist; the mesh {have}, or use 'largest'")
    if count > 1:
        dropped = len(faces) - sizes[index]
        warnings.append(
            f"kept component {index} of {count} ({sizes[index]} faces); dropped {dropped} faces of the others"
        )
    return np.flatnonzero(labels == index).tolist()


def _check_manifold_edges(faces: list[tuple[int, ...]], n: int, origin: list[int], name: str) -> None:
    he = half_edges(tuple(faces), n)
    counts = he.edge_face_counts()
    if counts.max() > 2:
        e = int(np.argmax(counts > 2))
        on_edge = [origin[f] for f in he.he_face[he.he_edge == e].tolist()]
        a, b = int(he.he_from[he.he_edge == e][0]), int(he.he_to[he.he_edge == e][0])
        raise UserError(
            f"{name}: edge ({min(a, b)}, {max(a, b)}) is shared by {len(on_edge)} faces "
            f"{tuple(on_edge)}; an edge may join at most two faces, remove or separate the extra ones"
        )


def _flip(face: tuple[int, ...]) -> tuple[int, ...]:
    return (face[0],) + face[:0:-1]


def _orient(
    vertices: np.ndarray, faces: list[tuple[int, ...]], origin: list[int], name: str
) -> list[tuple[int, ...]]:
    """Make the orientation consistent (keeping that of most faces), outward when closed; raise
    UserError if the surface is not orientable. Expects one edge-manifold component."""
    he = half_edges(tuple(faces), len(vertices))
    order = np.argsort(he.he_edge, kind="stable")
    edge_sorted = he.he_edge[order]
    pair = np.flatnonzero(edge_sorted[1:] == edge_sorted[:-1])
    h1, h2 = order[pair], order[pair + 1]
    f1, f2 = he.he_face[h1], he.he_face[h2]
    # Two faces agree when they run their shared edge in opposite directions.
    differ = (he.he_from[h1] == he.he_from[h2]).astype(np.int64)
    adjacency: list[list[tuple[int, int, int]]] = [[] for _ in faces]
    for a, b, d, e in zip(f1.tolist(), f2.tolist(), differ.tolist(), he.he_edge[h1].tolist()):
        adjacency[a].append((b, d, e))
        adjacency[b].append((a, d, e))
    flip = [-1] * len(faces)
    for root in range(len(faces)):
        if flip[root] >= 0:
            continue
        flip[root] = 0
        queue = deque([root])
        while queue:
            f = queue.popleft()
            for g, d, e in adjacency[f]:
                want = flip[f] ^ d
                if flip[g] < 0:
                    flip[g] = want
                    queue.append(g)
                elif flip[g] != want:
                    a, b = sorted(_edge_vertices(he, e))
                    raise UserError(
                        f"{name}: the surface is not orientable (one-sided, like a Moebius strip: faces "
                        f"{min(origin[f], origin[g])} and {max(origin[f], origin[g])} cannot agree across "
                        f"edge ({a}, {b})); "
                        f"origamifab needs a two-sided surface"
                    )
    flips = np.array(flip, dtype=bool)
    if 2 * flips.sum() > len(faces):
        flips = ~flips
    closed = len(pair) == he.n_edges  # every edge has two faces
    if closed:
        # Volume sign after the repair: flipped faces contribute with the opposite sign.
        contrib = _face_volumes(vertices, he)
        volume = float(np.where(flips, -contrib, contrib).sum())
        if volume < 0:
            flips = ~flips
    return [_flip(f) if s else f for f, s in zip(faces, flips.tolist())]


def _edge_vertices(he, e: int) -> tuple[int, int]:
    h = int(np.flatnonzero(he.he_edge == e)[0])
    return int(he.he_from[h]), int(he.he_to[h])


def _face_volumes(vertices: np.ndarray, he) -> np.ndarray:
    """(F,) signed volume of the cone from the centroid over each face (fan from corner 0)."""
    centred = vertices - vertices.mean(axis=0)
    corner0 = centred[he.he_from[he.face_start]][he.he_face]
    dets = np.einsum("ij,ij->i", corner0, np.cross(centred[he.he_from], centred[he.he_to])) / 6.0
    return np.add.reduceat(dets, he.face_start)


def _check_manifold_vertices(mesh: PolyMesh, origin: list[int], name: str) -> None:
    topo = Topology(mesh)
    if topo.nonmanifold_vertices:
        v = topo.nonmanifold_vertices[0]
        he_face = topo.he.he_face
        fans = [[origin[int(he_face[h])] for h in fan] for fan in topo.vertex_fan_groups[v]]
        listed = " and ".join(str(f) for f in fans[:3]) + (" ..." if len(fans) > 3 else "")
        raise UserError(
            f"{name}: vertex {v} joins {len(fans)} separate fans of faces {listed} (the surface is "
            f"pinched there); split the vertex into one per fan or remove faces"
        )


def _split_nonplanar(
    vertices: np.ndarray,
    faces: list[tuple[int, ...]],
    origin: list[int],
    tolerance: float,
    name: str,
    warnings: list[str],
) -> tuple[list[tuple[int, ...]], list[int]]:
    """Replace every non-planar polygon by triangles (in place, in order); warn how many.
    Returns the faces and, for each, the input file's index of the face it comes from."""
    nonplanar = set(_nonplanar_faces(vertices, faces, origin, tolerance, name))
    if not nonplanar:
        return faces, origin
    out: list[tuple[int, ...]] = []
    out_origin: list[int] = []
    for k, face in enumerate(faces):
        pieces = [face]
        if k in nonplanar:
            pieces = triangulate_polygon(vertices, face)
            if pieces is None:
                raise UserError(
                    f"{name}: face {origin[k]} {face} is non-planar and folds over itself on its "
                    f"best-fit plane, so it cannot be split into triangles; fix the polygon"
                )
        out.extend(pieces)
        out_origin.extend([origin[k]] * len(pieces))
    warnings.append(
        f"split {len(nonplanar)} non-planar polygons into {len(out) - len(faces) + len(nonplanar)} triangles "
        f"(planar means every corner within {tolerance:g} of the polygon's size from one plane)"
    )
    return out, out_origin


def _nonplanar_faces(
    vertices: np.ndarray, faces: list[tuple[int, ...]], origin: list[int], tolerance: float, name: str
) -> list[int]:
    """Indices of polygons (4+ corners) farther from their best-fit plane than tolerance x size.
    Raises UserError for a polygon that crosses or touches itself on that plane."""
    by_size: dict[int, list[int]] = {}
    for k, face in enumerate(faces):
        if len(face) > 3:
            by_size.setdefault(len(face), []).append(k)
    bad: list[int] = []
    for size, ks in by_size.items():
        pts = vertices[np.array([faces[k] for k in ks])]  # (m, size, 3)
        centred = pts - pts.mean(axis=1, keepdims=True)
        _, _, vt = np.linalg.svd(centred)
        distance = np.abs(np.einsum("mkj,mj->mk", centred, vt[:, 2, :])).max(axis=1)
        diameter = np.linalg.norm(pts[:, :, None, :] - pts[:, None, :, :], axis=-1).max(axis=(1, 2))
        flat = np.einsum("mkj,mij->mki", centred, vt[:, :2, :])  # (m, size, 2) on the plane
        crossing = _self_crossing(flat, diameter)
        if crossing.any():
            k = ks[int(np.argmax(crossing))]
            raise UserError(f"{name}: face {origin[k]} {faces[k]} crosses or touches itself; fix the polygon")
        bad.extend(np.array(ks)[distance > tolerance * diameter].tolist())
    return sorted(bad)


def _self_crossing(flat: np.ndarray, diameter: np.ndarray) -> np.ndarray:
    """(m,) True where a polygon's non-adjacent sides come within 1e-9 of its diameter (flat:
    (m, size, 2) corners of m polygons of one size, on their planes)."""
    m, size, _ = flat.shape
    pairs = np.array([(i, j) for i in range(size) for j in range(i + 2, size) if not (i == 0 and j == size - 1)])
    if len(pairs) == 0:
        return np.zeros(m, dtype=bool)
    end = np.roll(flat, -1, axis=1)
    p, q = flat[:, pairs[:, 0]], end[:, pairs[:, 0]]  # (m, pairs, 2)
    r, t = flat[:, pairs[:, 1]], end[:, pairs[:, 1]]
    proper = (_orient2(p, q, r) * _orient2(p, q, t) < 0) & (_orient2(r, t, p) * _orient2(r, t, q) < 0)
    near = np.minimum.reduce([_point_segment(r, p, q), _point_segment(t, p, q), _point_segment(p, r, t), _point_segment(q, r, t)])
    return (proper | (near <= 1e-9 * diameter[:, None])).any(axis=1)


def _orient2(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Twice the signed area of triangles abc (points in the last axis)."""
    return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])


def _point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points p to segments ab (points in the last axis)."""
    ab = b - a
    length2 = np.maximum((ab * ab).sum(axis=-1), 1e-300)
    t = np.clip(((p - a) * ab).sum(axis=-1) / length2, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def triangulate_polygon(vertices: np.ndarray, face: tuple[int, ...]) -> list[tuple[int, ...]] | None:
    """Split a simple polygon (planar or not) into triangles, keeping its orientation: of all
    triangulations by diagonals that lie inside it on its best-fit plane, the one whose smallest
    angle (in 3-D) is largest (dynamic programming, O(n^3) for n corners). None if none exists."""
    pts3 = vertices[list(face)]
    n = len(face)
    centred = pts3 - pts3.mean(axis=0)
    normal = 0.5 * np.cross(centred, np.roll(centred, -1, axis=0)).sum(axis=0)
    normal /= np.linalg.norm(normal)
    x = centred[np.argmax(np.linalg.norm(centred, axis=1))]
    x = x - normal * np.dot(x, normal)
    x /= np.linalg.norm(x)
    y = np.cross(normal, x)
    pts = np.stack([centred @ x, centred @ y], axis=1)  # counter-clockwise, like the face

    def usable(i: int, j: int) -> bool:
        if (j - i) % n in (1, n - 1):
            return True  # a side of the polygon
        for k in range(n):
            a, b = k, (k + 1) % n
            if len({a, b, i, j}) < 4:
                continue
            if _segments_meet(pts[i], pts[j], pts[a], pts[b]):
                return False
        return _inside_polygon(0.5 * (pts[i] + pts[j]), pts)

    ok = {(i, j): usable(i, j) for i in range(n) for j in range(i + 1, n)}
    best: dict[tuple[int, int], float] = {}
    split: dict[tuple[int, int], int] = {}
    for length in range(2, n):
        for i in range(n - length):
            j = i + length
            if not ok[(i, j)]:
                continue
            for k in range(i + 1, j):
                if not (ok[(i, k)] and ok[(k, j)]) or _cross2(pts[i], pts[k], pts[j]) <= 0:
                    continue
                value = min(
                    _min_angle(pts3[i], pts3[k], pts3[j]),
                    best.get((i, k), np.inf) if k - i > 1 else np.inf,
                    best.get((k, j), np.inf) if j - k > 1 else np.inf,
                )
                if (k - i > 1 and (i, k) not in best) or (j - k > 1 and (k, j) not in best):
                    continue
                if value > best.get((i, j), -np.inf):
                    best[(i, j)], split[(i, j)] = value, k
    if (0, n - 1) not in best:
        return None
    triangles: list[tuple[int, ...]] = []
    stack = [(0, n - 1)]
    while stack:
        i, j = stack.pop()
        k = split[(i, j)]
        triangles.append((face[i], face[k], face[j]))
        stack += [(a, b) for a, b in ((i, k), (k, j)) if b - a > 1]
    return triangles


def _segments_meet(p: np.ndarray, q: np.ndarray, r: np.ndarray, t: np.ndarray) -> bool:
    """True if segments pq and rt cross or touch (within 1e-9 of their extent)."""
    if _cross2(p, q, r) * _cross2(p, q, t) < 0 and _cross2(r, t, p) * _cross2(r, t, q) < 0:
        return True
    pts = np.stack([p, q, r, t])
    eps = 1e-9 * max(float(np.ptp(pts, axis=0).max()), 1e-300)
    near = _point_segment(np.stack([r, t, p, q]), np.stack([p, p, r, r]), np.stack([q, q, t, t]))
    return bool(near.min() <= eps)


def _inside_polygon(point: np.ndarray, pts: np.ndarray) -> bool:
    """Even-odd rule."""
    inside = False
    px, py = point
    for (ax, ay), (bx, by) in zip(pts, np.roll(pts, -1, axis=0)):
        if (ay > py) != (by > py) and px < ax + (py - ay) * (bx - ax) / (by - ay):
            inside = not inside
    return inside


def _cross2(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    return float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


def _min_angle(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    angles = []
    for p, q, r in ((a, b, c), (b, c, a), (c, a, b)):
        u, v = q - p, r - p
        angles.append(np.arctan2(np.linalg.norm(np.cross(u, v)), np.dot(u, v)))
    return float(min(angles))
