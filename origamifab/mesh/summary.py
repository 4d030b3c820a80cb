"""The topology summary of a loaded mesh: what `origamifab info` prints (load stage, DESIGN.md).

`summarize(mesh)` counts what a user checks before designing: vertices, edges, faces and their
sizes, boundary loops, Euler characteristic, genus, whether the surface is closed, its area and
bounding box, and the repairs that loading made (PolyMesh.warnings).
"""

from __future__ import annotations

from dataclasses import dataclass

from .polymesh import PolyMesh
from .topology import Topology

_POLYGON_NAMES = {3: "triangle", 4: "quad", 5: "pentagon", 6: "hexagon", 7: "heptagon", 8: "octagon"}


@dataclass(frozen=True)
class MeshSummary:
    """Counts and measures of one validated mesh."""

    name: str
    vertices: int
    edges: int
    faces: int
    face_sizes: dict[int, int]  # corners -> number of faces
    boundary_loops: int
    boundary_loop_lengths: tuple[int, ...]  # edges per loop
    euler: int
    genus: int
    closed: bool
    area: float
    bbox: tuple[tuple[float, float, float], tuple[float, float, float]]  # (min, max)
    warnings: tuple[str, ...]

    def to_json(self) -> dict:
        """A JSON-ready dict (face_sizes keys are strings, as JSON requires)."""
        return {
            "name": self.name,
            "vertices": self.vertices,
            "edges": self.edges,
            "faces": self.faces,
            "face_sizes": {str(k): v for k, v in self.face_sizes.items()},
            "boundary_loops": self.boundary_loops,
            "boundary_loop_lengths": list(self.boundary_loop_lengths),
            "boundary_edges": sum(self.boundary_loop_lengths),
            "euler": self.euler,
            "genus": self.genus,
            "closed": self.closed,
            "area": self.area,
            "bbox": {"min": list(self.bbox[0]), "max": list(self.bbox[1])},
            "warnings": list(self.warnings),
        }

    def to_text(self) -> str:
        """A few aligned lines for people."""
        sizes = ", ".join(f"{n} {_polygon_name(k, n)}" for k, n in self.face_sizes.items())
        if self.closed:
            boundary = "none (closed surface)"
        else:
            lengths = ", ".join(str(n) for n in self.boundary_loop_lengths)
            loops = "loop" if self.boundary_loops == 1 else "loops"
            boundary = f"{self.boundary_loops} {loops} ({lengths} edges)"
        lo, hi = self.bbox
        extent = " x ".join(f"{b - a:.4g}" for a, b in zip(lo, hi))
        corner = ", ".join(f"{a:.4g}" for a in lo)
        rows = [
            ("vertices", str(self.vertices)),
            ("edges", str(self.edges)),
            ("faces", f"{self.faces} ({sizes})"),
            ("boundary", boundary),
            ("euler", str(self.euler)),
            ("genus", str(self.genus)),
            ("area", f"{self.area:.6g}"),
            ("bounding box", f"{extent} from ({corner})"),
        ]
        lines = [self.name] + [f"  {key:<13} {value}" for key, value in rows]
        lines += [f"  note: {w}" for w in self.warnings]
        return "\n".join(lines)


def _polygon_name(corners: int, count: int) -> str:
    name = _POLYGON_NAMES.get(corners, f"{corners}-gon")
    return name if count == 1 else name + "s"


def summarize(mesh: PolyMesh) -> MeshSummary:
    """The summary of a validated mesh (see validate)."""
    topo = Topology(mesh)
    loops = topo.boundary_loops
    return MeshSummary(
        name=mesh.name,
        vertices=topo.n_used_vertices,
        edges=topo.n_edges,
        faces=topo.n_faces,
        face_sizes=topo.face_size_histogram,
        boundary_loops=len(loops),
        boundary_loop_lengths=tuple(len(loop) for loop in loops),
        euler=topo.euler,
        genus=topo.genus,
        closed=topo.closed,
        area=topo.area,
        bbox=topo.bbox,
        warnings=tuple(mesh.warnings),
    )
