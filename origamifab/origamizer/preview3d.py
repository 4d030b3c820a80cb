"""`origamifab design MESH --preview folded.png`: the folded model beside its crease pattern.

Place in the pipeline: after crease (and the folded form), a picture for the person who will fold.
Left: the foldedForm frame seen from above-front (orthographic), every face projected and drawn
back to front (painter's sort by depth, one matplotlib PolyCollection, fast for thousands of
faces). Surface faces are Lambert-shaded grey by their front normal; seen from behind (where the
surface is open, e.g. at a boundary, Figure 20) they are drawn darker; edge tucks orange and vertex
tucks blue, so the tucks show wherever the surface does not hide them. A closed surface folded
exactly hides every tuck (verified), so there only the surface's faces that face the viewer are
drawn (hidden_tucks): a depth sort of big surface faces against the small tuck faces just
behind them would draw some tucks over the surface. Seams (the surface faces'
sides, i.e. the mesh edges) are drawn as dark lines with the faces. Right: the crease pattern,
mountains red, valleys blue, boundary black, flat edges light grey (one NaN-broken line per
assignment). Matplotlib's Agg backend.
"""

from __future__ import annotations

import os
import time

import numpy as np

from ..errors import UserError
from ..pattern.crease_pattern import CreasePattern

TUCK_COLOURS = {"edge-tuck": np.array([0.94, 0.59, 0.16]), "vertex-tuck": np.array([0.27, 0.47, 0.86])}
EDGE_COLOURS = {"M": "#d62728", "V": "#1f4fd6", "B": "#000000", "F": "#c8c8c8"}
LIGHT = np.array([0.35, -0.45, 0.82])


def view_basis(elevation_deg: float = 25.0, azimuth_deg: float = -60.0) -> np.ndarray:
    """(3, 3) rows: screen right, screen up, towards the viewer."""
    el, az = np.radians(elevation_deg), np.radians(azimuth_deg)
    toward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    right = np.cross([0.0, 0.0, 1.0], toward)
    right /= np.linalg.norm(right)
    up = np.cross(toward, right)
    return np.stack([right, up, toward])


def _face_arrays(cp: CreasePattern, X: np.ndarray):
    """Padded (F, k, 3) corner array (last corner repeated) and each face's Newell normal."""
    k = max(len(f) for f in cp.faces)
    idx = np.array([f + [f[-1]] * (k - len(f)) for f in cp.faces], dtype=np.int64)
    P = X[idx]
    normal = np.cross(P, np.roll(P, -1, axis=1)).sum(axis=1)
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    return P, normal / np.where(length > 0, length, 1.0)


def folded_polygons(cp: CreasePattern, basis: np.ndarray, hidden_tucks: bool = False):
    """(polygons in screen coordinates back to front, RGB colours, edge colours, line widths); with
    hidden_tucks, of the surface faces that face the viewer only."""
    X = np.asarray(cp.folded, dtype=np.float64)
    P, n = _face_arrays(cp, X)
    kinds = np.array(cp.face_kind or ["surface"] * len(cp.faces))
    screen = P @ basis.T  # (F, k, 3): x, y, depth towards the viewer
    depth = screen[:, :, 2].mean(axis=1)
    facing = n @ basis[2]
    light = LIGHT / np.linalg.norm(LIGHT)
    lambert = np.abs(n @ light)
    colours = np.empty((len(P), 3))
    surface = kinds == "surface"
    front = surface & (facing >= 0)
    colours[front] = (0.35 + 0.6 * lambert[front])[:, None] * np.array([0.93, 0.93, 0.9])
    back = surface & (facing < 0)
    colours[back] = (0.2 + 0.35 * lambert[back])[:, None] * np.array([0.9, 0.85, 0.8])
    for kind, rgb in TUCK_COLOURS.items():
        m = kinds == kind
        colours[m] = (0.45 + 0.55 * lambert[m])[:, None] * rgb
    other = ~surface & ~np.isin(kinds, list(TUCK_COLOURS))
    colours[other] = 0.6
    order = np.argsort(depth, kind="stable")
    if hidden_tucks:
        order = order[front[order]]
    edge = np.where(surface, "#202020", "none")
    width = np.where(surface, 0.5, 0.0)
    return screen[order, :, :2], colours[order], edge[order], width[order]


def render_preview(cp: CreasePattern, path: str | os.PathLike[str], title: str = "",
                   elevation_deg: float = 25.0, azimuth_deg: float = -60.0, dpi: int = 110,
                   hidden_tucks: bool = False) -> float:
    """Draw the folded model and the crease pattern side by side into `path` (.png/.svg/.pdf,
    atomically); return the render time in seconds. hidden_tucks: the surface is closed and
    hides every tuck (an exact folded form of a closed mesh): draw its front faces only."""
    from pathlib import Path

    suffix = Path(path).suffix.lower()
    if suffix not in (".png", ".svg", ".pdf"):
        raise UserError(f"{Path(path).name}: a preview is .png, .svg or .pdf")
    if cp.folded is None or len(cp.folded) != len(cp.vertices) or not cp.faces:
        raise UserError("the crease pattern has no folded form to preview; design it first")
    t0 = time.perf_counter()
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure

    from ..fileio import atomic_open

    fig = Figure(figsize=(12, 6), dpi=dpi)
    ax3, ax2 = fig.subplots(1, 2)
    polys, colours, edges, widths = folded_polygons(cp, view_basis(elevation_deg, azimuth_deg), hidden_tucks)
    ax3.add_collection(PolyCollection(list(polys), facecolors=colours, edgecolors=edges,
                                      linewidths=widths, antialiaseds=False))
    lo, hi = polys.reshape(-1, 2).min(axis=0), polys.reshape(-1, 2).max(axis=0)
    pad = 0.03 * float(max(hi - lo))
    ax3.set_xlim(lo[0] - pad, hi[0] + pad)
    ax3.set_ylim(lo[1] - pad, hi[1] + pad)
    ax3.set_aspect("equal")
    ax3.set_axis_off()
    ax3.set_title("folded form (surface grey; the tucks are hidden inside)" if hidden_tucks else
                  "folded form (surface grey; tucks: edge orange, vertex blue)", fontsize=9)

    order = {"F": 0, "B": 1, "V": 2, "M": 3}
    for a in sorted(set(cp.assignment), key=lambda a: order.get(a, 0)):
        idx = cp.edges_with(a)
        # one polyline broken by NaNs per assignment: Agg draws it as one path (the bunny's exact
        # pattern, 180k creases: 1.4 -> 0.3 s, where a LineCollection draws a path per crease)
        segments = cp.vertices[cp.edges[idx]]
        xy = np.concatenate([segments, np.full((len(idx), 1, 2), np.nan)], axis=1).reshape(-1, 2)
        ax2.plot(xy[:, 0], xy[:, 1], color=EDGE_COLOURS.get(a, "#ff00ff"), linewidth=0.4 if a == "F" else 0.6,
                 label=f"{a} ({len(idx)})")
    xmin, ymin, xmax, ymax = cp.bounds()
    ax2.set_xlim(xmin, xmax)
    ax2.set_ylim(ymin, ymax)
    ax2.set_aspect("equal")
    ax2.set_axis_off()
    ax2.legend(loc="upper right", fontsize=7, frameon=False)
    ax2.set_title(f"crease pattern ({xmax - xmin:.0f} x {ymax - ymin:.0f} mm)", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    with atomic_open(path, "wb") as handle:
        fig.savefig(handle, format=suffix[1:])
    return time.perf_counter() - t0
