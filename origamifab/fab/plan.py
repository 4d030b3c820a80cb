"""Score planning: CreasePattern + Machine -> Job (DESIGN.md, plan stage).

Steps, in order:

1. Scale and place the sheet (the pattern's bounding box) on the bed in the view frame; refuse,
   giving both sizes, when it does not fit.
2. Give every crease an operation (M score-mountain, V score-valley, U perforate, C and B cut;
   `perforate` moves other assignments to the perforate operation) and a side: in a two-sided
   job a crease is scored from the side on which its operation's `prepares` fold is the crease's
   own fold seen from that side (the back sees M as V); a one-sided job scores everything from
   the front and tells the kinds apart by their dash patterns.
3. Per side and operation: merge creases into long chains (merge.py), break them at crease
   intersections and lay the dashes (dashes.py), mirror back-side geometry about the flip axis
   (registration.py), order and orient the strokes (order.py) starting where the tool is.
4. Cut slits and the outline on the last side, the outline last; with the hole-flip scheme the
   front ends by cutting the sheet's rectangle out of its carrier.
5. Convert to the machine's own frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import UserError
from ..pattern.crease_pattern import CreasePattern
from . import registration as reg
from .dashes import dash_chain
from .job import Job, Pass, PassSettings, Side
from .machine import Machine, Operation
from .merge import merge_edges
from .order import EFFORT, order_strokes

OP_OF = {"M": "score-mountain", "V": "score-valley", "U": "perforate", "C": "cut"}
FOLD_OF = {"M": "mountain", "V": "valley"}
PASS_ORDER = ("score-mountain", "score-valley", "perforate", "cut")
UNITLESS = ("unit", "")


@dataclass
class Placement:
    """Where the sheet lies: view-frame rectangle and the pattern -> view map."""

    scale: float
    offset: np.ndarray  # view position of the pattern's bbox minimum
    pmin: np.ndarray  # pattern bbox minimum
    sheet: tuple[float, float, float, float]  # view x0, y0, x1, y1

    def to_view(self, pts: np.ndarray) -> np.ndarray:
        return (np.asarray(pts, float) - self.pmin) * self.scale + self.offset


def usable_area(machine: Machine) -> tuple[float, float]:
    """Width and height (mm) of the bed a sheet may take: less the margins and the clearance."""
    c, m = machine.registration.clearance, machine.bed.margin
    return machine.bed.width - 2 * (m + c), machine.bed.height - 2 * (m + c)


def place_sheet(cp: CreasePattern, machine: Machine, scale: float | str | None,
                place: str | tuple[float, float]) -> Placement:
    """Scale and place the pattern's bounding box on the bed (view frame)."""
    x0, y0, x1, y1 = cp.bounds()
    w, h = x1 - x0, y1 - y0
    if w <= 0 or h <= 0:
        raise UserError("the crease pattern has no area (all vertices on a line); check the input file")
    uw, uh = usable_area(machine)
    if scale is None:
        unit = str(cp.extra.get("origamifab:sourceUnit", "mm"))
        scale = "fit" if unit in UNITLESS else 1.0
    if scale == "fit":
        s = min(uw / w, uh / h)
        if s <= 0:
            raise UserError(f"machine {machine.name!r} leaves no room on its bed (margin and clearance)")
    else:
        try:
            s = float(scale)
        except (TypeError, ValueError):
            raise UserError(f"--scale {scale!r}: expected a positive number or 'fit'") from None
        if not (s > 0 and math.isfinite(s)):
            raise UserError(f"--scale {scale!r}: expected a positive number or 'fit'")
    W, H = w * s, h * s
    if W > uw * (1 + 1e-9) or H > uh * (1 + 1e-9):
        fit = min(uw / w, uh / h)
        raise UserError(f"the sheet is {W:.1f} x {H:.1f} mm but machine {machine.name!r} takes at most "
                        f"{uw:.1f} x {uh:.1f} mm (bed {machine.bed.width:g} x {machine.bed.height:g} less "
                        f"margins); use --scale fit or --scale {math.floor(fit * 1000) / 1000:g}")
    c, m = machine.registration.clearance, machine.bed.margin
    lo_x, lo_y = m + c, m + c
    hi_x, hi_y = machine.bed.width - m - c - W, machine.bed.height - m - c - H
    if place == "center":
        vx, vy = (lo_x + hi_x) / 2, (lo_y + hi_y) / 2
    elif place == "corner":
        origin = machine.to_view(np.zeros(2))
        vx = lo_x if origin[0] < machine.bed.width / 2 else hi_x
        vy = lo_y if origin[1] < machine.bed.height / 2 else hi_y
    else:
        try:
            px, py = (float(v) for v in place)
        except (TypeError, ValueError):
            raise UserError(f"--place {place!r}: expected 'corner', 'center' or X,Y in mm") from None
        corners = machine.to_view(np.array([[px, py], [px + W, py + H]]))
        vx, vy = corners[:, 0].min(), corners[:, 1].min()
        if not (lo_x - 1e-9 <= vx <= hi_x + 1e-9 and lo_y - 1e-9 <= vy <= hi_y + 1e-9):
            raise UserError(f"--place {px:g},{py:g}: the {W:.1f} x {H:.1f} mm sheet would leave the usable "
                            f"bed of {machine.name!r}; use --place corner or center")
    return Placement(scale=s, offset=np.array([vx, vy]), pmin=np.array([x0, y0]),
                     sheet=(float(vx), float(vy), float(vx + W), float(vy + H)))


def _intersections(cp: CreasePattern) -> np.ndarray:
    """Vertex flags: three or more non-flat edges meet there (crease intersections)."""
    deg = np.zeros(len(cp.vertices), dtype=np.int64)
    live = [i for i, a in enumerate(cp.assignment) if a != "F"]
    if live:
        np.add.at(deg, cp.edges[live].ravel(), 1)
    return deg >= 3


def _outline(cp: CreasePattern) -> tuple[list[int], str | None]:
    """The sheet's outline edges: the B edges; without any, the edges of exactly one face (a
    file that left the boundary unassigned); and a note when it had to guess or found none."""
    b = [int(e) for e in cp.edges_with("B")]
    if b:
        return b, None
    if cp.faces:
        index = {tuple(sorted(map(int, e))): i for i, e in enumerate(cp.edges)}
        uses: dict[int, int] = {}
        for f in cp.faces:
            for a, c in zip(f, f[1:] + f[:1]):
                e = index.get((min(a, c), max(a, c)))
                if e is not None:
                    uses[e] = uses.get(e, 0) + 1
        b = sorted(e for e, k in uses.items() if k == 1)
        if b:
            return b, "the file marks no boundary (B) edges; the outline is the faces' boundary"
    return [], "the file has no boundary (B) edges and no faces: the sheet is not cut out"


def _is_rectangle(cp: CreasePattern, outline: list[int], tol: float) -> bool:
    b = outline
    if len(b) == 0:
        return False
    x0, y0, x1, y1 = cp.bounds()
    seg = cp.vertices[cp.edges[b]]
    length = float(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1).sum())
    pts = seg.reshape(-1, 2)
    on_edge = (np.minimum.reduce([abs(pts[:, 0] - x0), abs(pts[:, 0] - x1),
                                  abs(pts[:, 1] - y0), abs(pts[:, 1] - y1)]) <= tol)
    return bool(on_edge.all()) and abs(length - 2 * ((x1 - x0) + (y1 - y0))) <= 4 * tol


def _chains(cp: CreasePattern, edge_ids: list[int], op: Operation, placement: Placement,
            stops: np.ndarray) -> list[list[np.ndarray]]:
    """The pass's merged chains, each as its tool-down strokes (dashes) in order along it."""
    if not edge_ids:
        return []
    bend = math.pi if op.name == "cut" else math.radians(60.0)
    out: list[list[np.ndarray]] = []
    for chain in merge_edges(cp.vertices, cp.edges[edge_ids], bend=bend):
        pts = placement.to_view(cp.vertices[chain])
        strokes = dash_chain(pts, stops[chain], op.dash_on, op.dash_off, op.stop_short)
        if strokes:
            out.append(strokes)
    return out


def _order_chains(chains: list[list[np.ndarray]], here: np.ndarray, optimise: bool,
                  effort: int) -> list[np.ndarray]:
    """Order the chains (each run end to end, either way) for short travel; the dashes of one
    chain stay together, so the search works on chains, not on the many small dashes."""
    proxies = [np.array([c[0][0], c[-1][-1]]) for c in chains]
    tour = order_strokes(proxies, start=here, improve=optimise, effort=effort)
    out: list[np.ndarray] = []
    for k, r in zip(tour.order, tour.reversed):
        out.extend([s[::-1] for s in reversed(chains[k])] if r else chains[k])
    return out


def _settings(op: Operation) -> PassSettings:
    return PassSettings(speed=op.speed, power=op.power, force=op.force, repeats=op.passes,
                        tool=op.tool, offset=op.offset)


def _assign(cp: CreasePattern, machine: Machine, two: bool, perforate: tuple[str, ...],
            outline: set[int]) -> tuple[dict[tuple[str, str], list[int]], int, int]:
    """Edges by (side, operation): side "front", "back", or "last" (cut slits, on the last
    side); with the crease count and how many creases a one-sided job scores against their
    score's prepared fold."""
    groups: dict[tuple[str, str], list[int]] = {}
    creases = mismatched = 0
    for e, a in enumerate(cp.assignment):
        if a in ("F", "B") or e in outline:
            continue
        op = "perforate" if a in perforate else OP_OF[a]
        creases += a != "C"
        side = "front"
        if a == "C":
            side = "last"
        elif a in FOLD_OF:
            prepares = machine.operations[op].prepares
            if prepares in FOLD_OF.values() and prepares != FOLD_OF[a]:
                if two:
                    side = "back"
                else:
                    mismatched += 1
        groups.setdefault((side, op), []).append(e)
    return groups, creases, mismatched


def plan(cp: CreasePattern, machine: Machine, sides: str | None = None,
         scale: float | str | None = None, place: str | tuple[float, float] = "corner",
         perforate: tuple[str, ...] = (), tolerance: float | None = None,
         optimise: bool = True, effort: int = EFFORT, draw: bool = False) -> Job:
    """Plan `cp` for `machine` (see the module docstring).

    sides: "two", "one" or None for the profile's default. scale: None (1, or fit the bed for a
    unitless FOLD file), a number, or "fit". place: "corner" (near the machine origin), "center",
    or (x, y) machine mm of the sheet's corner nearest the origin. perforate: assignments
    ("M", "V", "U") run as perforations instead of scores. effort: the stroke-order
    improvement's work at most (order.Effort's units, not seconds: the same pattern always
    gets the same job), shared among the passes by size. tolerance: the registration the
    back side must reach (mm), checked against the profile. draw: a check plot: one side, every
    pass run with the `draw` operation's settings (a pen), each kind keeping its dash pattern.
    """
    sides = "one" if draw else (sides or machine.registration.sides)
    _check_options(machine, sides, perforate, tolerance)
    placement = place_sheet(cp, machine, scale, place)
    two = sides == "two"
    outline, outline_note = _outline(cp)
    groups, creases, mismatched = _assign(cp, machine, two, perforate, set(outline))
    notes = [outline_note] if outline_note else []
    if two and not any(k[0] == "back" for k in groups):
        two = False  # nothing to score from the back: no flip
        notes.append("every crease is scored from the front; the job has one side")
    work = _Work(cp, machine, placement, _intersections(cp), groups, outline,
                 _is_rectangle(cp, outline, max(machine.resolution, 1e-6 * max(cp.bounds()))),
                 two and machine.registration.method == "hole-flip", optimise, draw,
                 effort / max(1, sum(len(v) for v in groups.values()) + len(outline)))
    side_names = ["front", "back"] if two else ["front"]
    here = machine.to_view(np.zeros(2))
    out_sides: list[Side] = []
    for si, name in enumerate(side_names):
        side, here = work.side(name, si == len(side_names) - 1, two, here)
        out_sides.append(side)
    x0, y0, x1, y1 = placement.sheet
    corners = machine.to_machine(np.array([[x0, y0], [x1, y1]]))
    if draw:
        notes.append("draw: a check plot with the draw operation; nothing is scored or cut")
    elif mismatched:
        notes.append(f"one-sided: {mismatched} creases are scored from the side that prepares the "
                     "opposite fold; fold them against the score")
    unit = str(cp.extra.get("origamifab:sourceUnit", "mm"))
    if scale is None and unit in UNITLESS:
        notes.append(f"the FOLD file has no length unit; scaled to fit the bed ({x1 - x0:.1f} x {y1 - y0:.1f} mm)")
    return Job(
        machine_name=machine.name,
        sides=out_sides,
        sheet_size=(x1 - x0, y1 - y0),
        sheet_origin=(float(corners[:, 0].min()), float(corners[:, 1].min())),
        travel_speed=machine.travel_speed,
        meta={
            "scale": placement.scale,
            "sides": "two" if two else "one",
            "creases": creases,
            "registration": machine.registration.method if two else "none",
            "tolerance": machine.registration.tolerance if two else 0.0,
            "flip_axis": machine.flip_axis,
            "mismatched": mismatched,
            "notes": notes,
        },
    )


def _check_options(machine: Machine, sides: str, perforate: tuple[str, ...], tolerance: float | None) -> None:
    """UserError for a sides or perforate value plan does not know, or a two-sided job the
    profile's registration cannot hold to `tolerance`."""
    if sides not in ("one", "two"):
        raise UserError(f"--sides {sides!r}: expected 'one' or 'two'")
    for a in perforate:
        if a not in ("M", "V", "U"):
            raise UserError(f"--perforate {a!r}: expected a list of M, V, U")
    if sides == "two":
        reg.check_two_sided(machine, tolerance)


@dataclass(frozen=True)
class _Work:
    """What every side's passes are made from: the placed pattern, its creases grouped by (side,
    operation) (_assign), the outline and whether it is a rectangle, whether the front cuts the
    sheet out (hole-flip), and the order's effort per edge."""

    cp: CreasePattern
    machine: Machine
    placement: Placement
    stops: np.ndarray  # the crease intersections (_intersections)
    groups: dict
    outline: list[int]
    rect: bool
    hole_flip: bool
    optimise: bool
    draw: bool
    per_edge_effort: float

    def side(self, name: str, last: bool, two: bool, here: np.ndarray) -> tuple[Side, np.ndarray]:
        """One side's passes in PASS_ORDER, each ordered from where the tool is (`here`, view
        frame); (the side, where the tool is after it)."""
        machine = self.machine
        side = Side(name=name, instruction="" if name == "front" else reg.instruction(machine))
        if two and machine.registration.method == "marks":
            side.marks = [machine.to_machine(m) for m in reg.marks(machine, self.placement.sheet)]
        for op_name in PASS_ORDER:
            parts = self._parts(name, op_name, last)
            if not parts:
                continue
            ordered: list[np.ndarray] = []
            op = machine.operations[op_name]
            repeats = machine.operations["draw"].passes if self.draw else op.passes
            for group in parts:  # slits before the outline: each group ordered on its own
                if name == "back":
                    group = [[reg.mirror(s, self.placement.sheet, machine.flip_axis) for s in c] for c in group]
                run = _order_chains(group, here, self.optimise, int(self.per_edge_effort * len(group)))
                here = run[-1][-1] if repeats % 2 == 1 else run[-1][0]
                ordered.extend(run)
            run_as = machine.operations["draw"] if self.draw else op
            side.passes.append(Pass(operation="draw" if self.draw else op_name, settings=_settings(run_as),
                                    strokes=[machine.to_machine(s) for s in ordered]))
        return side, here

    def _parts(self, name: str, op_name: str, last: bool) -> list[list[list[np.ndarray]]]:
        """The groups of chains of strokes one pass of a side runs (its creases; for the cut, then
        the outline: on the last side, or with hole-flip on the front, the sheet's rectangle
        where the outline is not one)."""
        cp, op, placement, stops = self.cp, self.machine.operations[op_name], self.placement, self.stops
        parts: list[list[list[np.ndarray]]] = []
        ids = list(self.groups.get((name, op_name), []))
        if last:
            ids += self.groups.get(("last", op_name), [])
        if ids:
            parts.append(_chains(cp, ids, op, placement, stops))
        if op_name == "cut":
            if self.hole_flip and name == "front":
                x0, y0, x1, y1 = placement.sheet
                if self.rect:
                    parts.append(_chains(cp, self.outline, op, placement, stops))
                else:
                    parts.append([[np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]])]])
            elif last and self.outline and not (self.hole_flip and self.rect):
                parts.append(_chains(cp, self.outline, op, placement, stops))
        return [p for p in parts if p]
