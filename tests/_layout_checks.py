"""Independent geometric checks of a Layout against its input mesh (shared by the solver tests):
congruence, trapezoids, convex vertex molecules, tiling of one convex sheet without overlap."""

from __future__ import annotations

import numpy as np
from shapely.geometry import Polygon
from shapely.ops import unary_union

from origamifab.origamizer.layout import Layout


def signed_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def check_congruent(layout: Layout, rel: float = 1e-9) -> None:
    verts = layout.disk.vertices
    for poly in layout.polygons:
        P3 = verts[list(poly.corners)]
        scale = max(np.ptp(P3, axis=0).max(), 1e-300)
        d3 = np.linalg.norm(P3[:, None] - P3[None], axis=-1)
        d2 = np.linalg.norm(poly.coords[:, None] - poly.coords[None], axis=-1)
        assert np.abs(d3 - d2).max() <= rel * scale, f"{poly.kind} {poly.element} not congruent"
        if poly.kind == "surface":
            assert signed_area(poly.coords) > 0, "surface polygon flipped"
            assert poly.element >= 0


def check_trapezoids(layout: Layout, rel: float = 1e-9) -> None:
    verts = layout.disk.vertices
    for em in layout.edge_molecules:
        A0, B0, B1, A1 = em.corners
        if em.j < 0:
            assert np.allclose(A0, B0) and np.allclose(A1, B1)
            assert em.w_ij >= -rel
            assert abs(np.linalg.norm(A1 - A0) - em.w_ij) <= rel * (1 + em.w_ij)
            continue
        ell = np.linalg.norm(verts[em.i] - verts[em.j])
        tol = rel * max(ell, 1.0) * 10
        assert abs(np.linalg.norm(B0 - A0) - ell) <= tol and abs(np.linalg.norm(B1 - A1) - ell) <= tol
        # isosceles: the diagonals are equal and the bases parallel
        assert abs(np.linalg.norm(B1 - A0) - np.linalg.norm(B0 - A1)) <= tol
        a, b = A1 - A0, B1 - B0
        assert abs(a[0] * b[1] - a[1] * b[0]) <= tol * (np.linalg.norm(a) + np.linalg.norm(b) + 1)
        assert np.dot(a, b) >= -tol, "bases point opposite ways: crossed trapezoid"
        assert min(np.linalg.norm(B1 - A0), np.linalg.norm(B0 - A1)) >= ell - tol
        assert abs(np.linalg.norm(a) - em.w_ij) <= tol and abs(np.linalg.norm(b) - em.w_ji) <= tol
        assert signed_area(em.corners) > 0, "trapezoid not counter-clockwise"


def check_vertex_molecules_convex(layout: Layout, tol: float = 1e-9) -> None:
    """Every vertex molecule is convex, except at corners of digons inserted by edge splitting
    (Section 7: those lie on an arc; the hull of the other corners must stay convex)."""
    for vm in layout.vertex_molecules:
        split = np.array([layout.polygons[p].kind == "digon" and not layout.polygons[p].on_outline
                          for p in vm.corner_polygons], dtype=bool)
        c = vm.corners[~split]
        e = np.roll(c, -1, axis=0) - c
        keep = np.linalg.norm(e, axis=1) > 1e-12
        e = e[keep]
        cross = e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1)
        scale = np.linalg.norm(e, axis=1).max() ** 2 if len(e) else 1.0
        assert cross.min() >= -tol * scale, f"vertex molecule {vm.vertex} not convex"
        assert signed_area(vm.corners) >= -tol * scale


def check_tiling(layout: Layout, rel: float = 1e-7) -> None:
    """Pieces (surface polygons, trapezoids, vertex molecules) tile the convex outline with no
    overlap and no gap."""
    out = layout.outline
    e = np.roll(out, -1, axis=0) - out
    cross = e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1)
    sheet = signed_area(out)
    assert sheet > 0
    assert cross.min() >= -1e-9 * sheet, "outline not convex"
    pieces = [p.coords for p in layout.polygons if p.kind == "surface"]
    pieces += [em.corners for em in layout.edge_molecules if em.j >= 0]
    pieces += [vm.corners for vm in layout.vertex_molecules]
    areas = [signed_area(p) for p in pieces]
    assert min(areas) >= -1e-12 * sheet
    shapes = [Polygon(p).buffer(0) for p, a in zip(pieces, areas) if a > 1e-12 * sheet]
    union = unary_union(shapes)
    total = sum(areas)
    assert abs(total - sheet) <= rel * sheet, f"pieces cover {total} of sheet {sheet}"
    assert abs(union.area - total) <= rel * sheet, "pieces overlap"
    assert union.symmetric_difference(Polygon(out)).area <= rel * sheet, "pieces leave the sheet"


def check_report(layout: Layout) -> None:
    for key, entry in layout.report["conditions"].items():
        if entry["required"] and entry["min_slack"] is not None:
            assert entry["min_slack"] >= -1e-9, f"condition ({key}) violated: {entry}"
            assert entry["violations"] == 0


def check_layout(layout: Layout) -> None:
    check_congruent(layout)
    check_trapezoids(layout)
    check_vertex_molecules_convex(layout)
    check_tiling(layout)
    check_report(layout)
