"""Loading: a mesh file -> a validated PolyMesh (the first stage of the pipeline, DESIGN.md).

OBJ, OFF and PLY are parsed by origamifab and keep polygons as polygons (the method maps
polygons). STL and GLB/glTF, which hold triangles only, are read through trimesh. Every format is
then welded: vertices closer than `WELD_TOLERANCE` times the bounding-box diagonal become one
(triangle soups such as STL need this; in OBJ/OFF it joins duplicated seams, with a warning).
In STL, PLY and GLB/glTF, faces that welding collapses to fewer than 3 vertices are dropped with a
warning. The result goes through `validate`, which repairs what it can and raises a one-line
UserError for the rest.

Indices in messages are 0-based (face 0 is the first face in the file, vertex 0 the first vertex).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import UserError
from .ply import parse_ply
from .polymesh import PolyMesh
from .validate import Component, check_finite, validate

WELD_TOLERANCE = 1e-6  # relative to the bounding-box diagonal of the vertices

OWN_FORMATS = {".obj": "OBJ", ".off": "OFF"}  # text, indexed: duplicates merged with a warning
SOUP_FORMATS = {".stl": "STL", ".ply": "PLY", ".glb": "GLB", ".gltf": "glTF"}  # often soups
SUPPORTED = ", ".join(sorted(set(OWN_FORMATS.values()) | set(SOUP_FORMATS.values())))


def load_mesh(path: str | os.PathLike[str], component: Component = None) -> PolyMesh:
    """Read, weld and validate the mesh at `path`.

    `component` picks one connected component of a mesh that has several: "largest" or an index
    (0 is the largest; see validate). Raises UserError for anything that cannot be used.
    """
    file = Path(path)
    name = file.name
    suffix = file.suffix.lower()
    if suffix not in OWN_FORMATS and suffix not in SOUP_FORMATS:
        raise UserError(
            f"{name}: unknown mesh format {suffix or '(no extension)'!r}; use one of {SUPPORTED}"
        )
    if file.is_dir():
        raise UserError(f"{name}: is a folder, not a mesh file; give the path of the file")
    if not file.is_file():
        raise UserError(f"{name}: no such file ({file}); check the path")
    warnings: list[str] = []
    if suffix in OWN_FORMATS:
        data = _read_bytes(file)
        if b"\0" in data:
            raise UserError(f"{name}: not a text {OWN_FORMATS[suffix]} file (it holds binary data)")
        text = data.decode("utf-8", errors="replace")
        parse = parse_obj if suffix == ".obj" else parse_off
        vertices, faces = parse(text, name)
    elif suffix == ".ply":
        vertices, faces = parse_ply(_read_bytes(file), name)
    else:
        vertices, faces = _read_with_trimesh(file, SOUP_FORMATS[suffix])
    if len(faces) == 0:
        raise UserError(f"{name}: the file has no faces; export the mesh's faces, not only its points")
    _check_indices(faces, len(vertices), name)
    check_finite(vertices, name)
    vertices, faces, merged = weld(vertices, faces, WELD_TOLERANCE)
    if merged and suffix in OWN_FORMATS:
        warnings.append(f"merged {merged} duplicate vertices (closer than {WELD_TOLERANCE:g} of the mesh size)")
    origin = None
    if suffix in SOUP_FORMATS:
        kept = [k for k, f in enumerate(faces) if len(set(f)) >= 3]
        if len(kept) != len(faces):
            warnings.append(f"dropped {len(faces) - len(kept)} faces that welding collapsed")
            faces, origin = [faces[k] for k in kept], kept
    mesh = PolyMesh(vertices, faces, name=name, warnings=tuple(warnings), face_origin=origin)
    return validate(mesh, component=component)


def _read_bytes(file: Path) -> bytes:
    try:
        return file.read_bytes()
    except OSError as exc:
        raise UserError(f"{file.name}: cannot read the file ({exc.strerror}); check its permissions") from exc


# ---------------------------------------------------------------------------------- OBJ
def _logical_lines(text: str):
    """(line number, content) with comments removed and backslash continuations joined."""
    pending = ""
    start = 0
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].rstrip()
        if not pending:
            start = number
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        yield start, pending + line
        pending = ""
    if pending:
        yield start, pending


def parse_obj(text: str, name: str = "mesh.obj") -> tuple[np.ndarray, list[tuple[int, ...]]]:
    """Vertices and polygon faces of a Wavefront OBJ text (0-based indices, polygons kept)."""
    coords: list[tuple[float, float, float]] = []
    faces: list[tuple[int, ...]] = []
    for number, line in _logical_lines(text):
        parts = line.split()
        if not parts:
            continue
        key = parts[0]
        if key == "v":
            if len(parts) < 4:
                raise UserError(f"{name}: line {number}: a vertex needs x y z coordinates; fix the line")
            try:
                coords.append((float(parts[1]), float(parts[2]), float(parts[3])))
            except ValueError:
                raise UserError(f"{name}: line {number}: vertex coordinates {' '.join(parts[1:4])!r} are not numbers") from None
        elif key == "f":
            if len(parts) < 2:
                raise UserError(f"{name}: line {number}: a face with no vertices; remove the line")
            face = []
            for token in parts[1:]:
                ref = token.split("/", 1)[0]
                try:
                    index = int(ref)
                except ValueError:
                    raise UserError(f"{name}: line {number}: face vertex {token!r} is not an index") from None
                if index == 0:
                    raise UserError(f"{name}: line {number}: face vertex index 0 (OBJ indices start at 1)")
                # Negative indices count back from the last vertex defined so far.
                face.append(index - 1 if index > 0 else len(coords) + index)
                if face[-1] < 0:
                    raise UserError(
                        f"{name}: line {number}: face vertex {index} points before the first vertex "
                        f"(only {len(coords)} defined so far)"
                    )
            faces.append(tuple(face))
    return np.array(coords, dtype=np.float64).reshape(-1, 3), faces


# ---------------------------------------------------------------------------------- OFF
def parse_off(text: str, name: str = "mesh.off") -> tuple[np.ndarray, list[tuple[int, ...]]]:
    """Vertices and polygon faces of an OFF text: OFF/COFF/NOFF/CNOFF/STOFF headers (or none),
    comments, faces of any size, extra (colour, normal, texture) columns ignored."""
    lines = [(n, line.split()) for n, line in _logical_lines(text) if line.strip()]
    if not lines:
        raise UserError(f"{name}: the file is empty; it needs an OFF header, counts, vertices and faces")
    pos = 0
    number, head = lines[0]
    counts_tokens = head
    keyword = head[0]
    if keyword.upper().endswith("OFF"):
        prefix = keyword[:-3].upper()
        if "4" in prefix or prefix.startswith("N") and prefix.endswith("N") and keyword[:-3].startswith("n"):
            raise UserError(f"{name}: {keyword} (not 3-D) files are not supported; save a plain 3-D OFF")
        if len(head) > 1 and head[1].upper() == "BINARY":
            raise UserError(f"{name}: binary OFF is not supported; save it as text OFF")
        counts_tokens = head[1:]
        pos = 1
        if not counts_tokens:
            if len(lines) < 2:
                raise UserError(f"{name}: line {number}: the header must be followed by vertex, face and edge counts")
            number, counts_tokens = lines[1]
            pos = 2
    else:
        pos = 1
    try:
        n_vertices, n_faces = int(counts_tokens[0]), int(counts_tokens[1])
    except (ValueError, IndexError):
        raise UserError(f"{name}: line {number}: expected vertex and face counts, got {' '.join(counts_tokens)!r}") from None
    if n_vertices < 0 or n_faces < 0:
        raise UserError(f"{name}: line {number}: negative counts")
    if len(lines) - pos < n_vertices + n_faces:
        raise UserError(
            f"{name}: the header promises {n_vertices} vertices and {n_faces} faces but the file "
            f"has only {len(lines) - pos} data lines; the file is truncated"
        )
    coords = np.empty((n_vertices, 3), dtype=np.float64)
    for k in range(n_vertices):
        number, parts = lines[pos + k]
        try:
            coords[k] = [float(x) for x in parts[:3]]
        except ValueError:
            raise UserError(f"{name}: line {number}: vertex {k} needs x y z numbers, got {' '.join(parts)!r}") from None
    pos += n_vertices
    faces: list[tuple[int, ...]] = []
    for k in range(n_faces):
        number, parts = lines[pos + k]
        try:
            size = int(parts[0])
            face = tuple(int(x) for x in parts[1 : 1 + size])
        except ValueError:
            raise UserError(f"{name}: line {number}: face {k} must be a count then vertex indices, got {' '.join(parts)!r}") from None
        if len(face) != size:
            raise UserError(f"{name}: line {number}: face {k} says {size} vertices but lists {len(face)}")
        faces.append(face)
    return coords, faces


# ---------------------------------------------------------------------------------- trimesh
def _read_with_trimesh(file: Path, kind: str) -> tuple[np.ndarray, list[tuple[int, ...]]]:
    """Triangles of an STL/GLB/glTF file (a scene's meshes joined, transforms applied)."""
    import logging

    import trimesh

    if file.stat().st_size == 0:
        raise UserError(f"{file.name}: the file is empty; export the mesh again")
    logging.getLogger("trimesh").setLevel(logging.ERROR)
    try:
        loaded = trimesh.load(str(file), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for broken files
        detail = _not_the_format(file, kind, exc) or (str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
        raise UserError(f"{file.name}: cannot read it as {kind} ({detail}); check the file") from exc
    vertices = np.asarray(getattr(loaded, "vertices", np.zeros((0, 3))), dtype=np.float64)
    faces = np.asarray(getattr(loaded, "faces", np.zeros((0, 3))), dtype=np.int64)
    return vertices.reshape(-1, 3), [tuple(f) for f in faces.reshape(-1, 3).tolist()]


def _not_the_format(file: Path, kind: str, exc: Exception) -> str | None:
    """Why trimesh could not read an STL or glTF file, where its error `exc` would not say (None
    otherwise): it names whatever its last guess tripped on (an optional module for guessing a
    text encoding, a variable of its own glTF reader)."""
    import json

    data = file.read_bytes()
    if kind == "STL":
        count = int.from_bytes(data[80:84], "little") if len(data) >= 84 else 0
        if len(data) >= 84 and len(data) == 84 + 50 * count:
            return None  # a binary STL by its size: trimesh's error is about its contents
        try:
            text = data.decode("ascii")
        except UnicodeDecodeError:
            return f"not ASCII text, nor binary STL: its header's count of triangles does not fit its {len(data)} bytes"
        return None if text.lstrip().lower().startswith("solid") else "it is text, but not ASCII STL, which starts with 'solid'"
    if kind == "glTF":
        try:
            json.loads(data)
        except (UnicodeDecodeError, ValueError):
            return "a glTF file is JSON text, and this is not"
        if isinstance(exc, FileNotFoundError):
            return f"the file {exc} it refers to is not beside it"
        if isinstance(exc, (NameError, KeyError, IndexError, TypeError, AttributeError)):
            return "its meshes, accessors or buffers are missing or broken"
    return None


# ---------------------------------------------------------------------------------- shared
def _check_indices(faces: list[tuple[int, ...]], n_vertices: int, name: str) -> None:
    for k, face in enumerate(faces):
        for index in face:
            if index < 0 or index >= n_vertices:
                raise UserError(
                    f"{name}: face {k} refers to vertex {index} but there are only {n_vertices} "
                    f"vertices (0-based); fix the face"
                )


def weld(
    vertices: np.ndarray, faces: list[tuple[int, ...]], tolerance: float
) -> tuple[np.ndarray, list[tuple[int, ...]], int]:
    """Merge vertices closer than `tolerance` x the bounding-box diagonal of the used vertices.

    Clusters are joined transitively; each keeps the coordinates of its lowest-numbered vertex,
    and the kept vertices keep their order. Returns (vertices, faces, number of merged vertices).
    Vertices no face uses are left alone (validate drops them).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    n = len(vertices)
    if n == 0 or not faces:
        return vertices, faces, 0
    used = np.zeros(n, dtype=bool)
    for face in faces:
        used[list(face)] = True
    pts = vertices[used]
    diagonal = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))
    radius = tolerance * diagonal
    if radius == 0.0:
        pairs = np.zeros((0, 2), dtype=np.int64)
    else:
        pairs = cKDTree(pts).query_pairs(radius, output_type="ndarray")
    if len(pairs) == 0:
        return vertices, faces, 0
    used_index = np.flatnonzero(used)
    a, b = used_index[pairs[:, 0]], used_index[pairs[:, 1]]
    graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    # Representative of each cluster: its lowest vertex index.
    rep = np.full(labels.max() + 1, n, dtype=np.int64)
    np.minimum.at(rep, labels, np.arange(n))
    keep = rep[labels] == np.arange(n)
    new_index = np.cumsum(keep) - 1
    mapping = new_index[rep[labels]]
    merged = int(n - keep.sum())
    mapped = mapping.tolist()
    return vertices[keep], [tuple(mapped[i] for i in f) for f in faces], merged
