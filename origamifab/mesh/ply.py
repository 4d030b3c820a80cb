"""PLY reader (ASCII, binary little- and big-endian) that keeps polygons as polygons.

Part of the load stage: `load_mesh` uses it for .ply files (trimesh would triangulate quads). It
reads the `vertex` element's x, y, z and the `face` element's vertex_indices (or vertex_index)
list; every other element and property (normals, colours, edges, materials) is skipped.
"""

from __future__ import annotations

import numpy as np

from ..errors import UserError

_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip


class _Property:
    def __init__(self, name: str, kind: str, count_kind: str | None = None) -> None:
        self.name = name
        self.kind = kind  # numpy type code of the value (of each item, for a list)
        self.count_kind = count_kind  # numpy type code of a list's length; None for a scalar


class _Element:
    def __init__(self, name: str, count: int) -> None:
        self.name = name
        self.count = count
        self.properties: list[_Property] = []


def parse_ply(data: bytes, name: str = "mesh.ply") -> tuple[np.ndarray, list[tuple[int, ...]]]:
    """Vertices (n, 3) and polygon faces (0-based) of a PLY file's bytes."""
    if not data:
        raise UserError(f"{name}: the file is empty; export the mesh again")
    fmt, elements, body = _header(data, name)
    if fmt == "ascii":
        values = _read_ascii(body.decode("latin-1"), elements, name)
    else:
        order = "<" if fmt == "binary_little_endian" else ">"
        values = _read_binary(body, elements, order, name)
    vertex = values.get("vertex")
    if vertex is None or not all(axis in vertex for axis in ("x", "y", "z")):
        raise UserError(f"{name}: no vertex element with x, y, z properties; export the vertex positions")
    vertices = np.stack([np.asarray(vertex[a], dtype=np.float64) for a in ("x", "y", "z")], axis=1)
    face = values.get("face", {})
    lists = face.get("vertex_indices", face.get("vertex_index"))
    if lists is None:
        return vertices, []
    return vertices, [tuple(int(i) for i in f) for f in lists]


def _header(data: bytes, name: str) -> tuple[str, list[_Element], bytes]:
    if not data.startswith(b"ply"):
        raise UserError(f"{name}: not a PLY file (it does not start with 'ply')")
    end = data.find(b"end_header")
    if end < 0:
        raise UserError(f"{name}: the PLY header has no end_header line; the file is damaged")
    newline = data.find(b"\n", end)
    body = data[newline + 1 :] if newline >= 0 else b""
    fmt = ""
    elements: list[_Element] = []
    for number, raw in enumerate(data[:end].decode("latin-1").splitlines()[1:], start=2):
        parts = raw.split()
        if not parts or parts[0] in ("comment", "obj_info"):
            continue
        try:
            if parts[0] == "format":
                fmt = parts[1]
                if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
                    raise UserError(f"{name}: line {number}: unknown PLY format {fmt!r}")
            elif parts[0] == "element":
                elements.append(_Element(parts[1], int(parts[2])))
            elif parts[0] == "property":
                if not elements:
                    raise UserError(f"{name}: line {number}: a property before any element")
                if parts[1] == "list":
                    prop = _Property(parts[4], _TYPES[parts[3]], _TYPES[parts[2]])
                else:
                    prop = _Property(parts[2], _TYPES[parts[1]])
                elements[-1].properties.append(prop)
            else:
                raise UserError(f"{name}: line {number}: unknown header line {raw.strip()!r}")
        except (IndexError, KeyError, ValueError):
            raise UserError(f"{name}: line {number}: cannot read header line {raw.strip()!r}") from None
    if not fmt:
        raise UserError(f"{name}: the PLY header has no format line; the file is damaged")
    return fmt, elements, body


def _read_ascii(text: str, elements: list[_Element], name: str) -> dict[str, dict[str, list]]:
    tokens = text.split()
    pos = 0
    values: dict[str, dict[str, list]] = {}
    try:
        for element in elements:
            columns: dict[str, list] = {p.name: [] for p in element.properties}
            for _ in range(element.count):
                for prop in element.properties:
                    if prop.count_kind is None:
                        columns[prop.name].append(float(tokens[pos]))
                        pos += 1
                    else:
                        n = int(tokens[pos])
                        columns[prop.name].append([int(float(t)) for t in tokens[pos + 1 : pos + 1 + n]])
                        if len(columns[prop.name][-1]) != n:
                            raise IndexError
                        pos += 1 + n
            values[element.name] = columns
    except IndexError:
        raise UserError(f"{name}: the PLY data ends early (element {element.name!r}); the file is truncated") from None
    except ValueError:
        raise UserError(f"{name}: PLY value {tokens[pos]!r} in element {element.name!r} is not a number") from None
    return values


def _read_binary(body: bytes, elements: list[_Element], order: str, name: str) -> dict[str, dict[str, list]]:
    values: dict[str, dict[str, list]] = {}
    offset = 0
    for element in elements:
        scalars = [p for p in element.properties if p.count_kind is None]
        if len(scalars) == len(element.properties):
            dtype = np.dtype([(p.name, order + p.kind) for p in element.properties])
            size = dtype.itemsize * element.count
            if offset + size > len(body):
                raise UserError(f"{name}: the PLY data ends early (element {element.name!r}); the file is truncated")
            rows = np.frombuffer(body, dtype=dtype, count=element.count, offset=offset)
            values[element.name] = {p.name: rows[p.name] for p in element.properties}
            offset += size
        else:
            columns, offset = _read_binary_rows(body, offset, element, order, name)
            values[element.name] = columns
    return values


def _read_binary_rows(
    body: bytes, offset: int, element: _Element, order: str, name: str
) -> tuple[dict[str, list], int]:
    """Rows with list properties: at once when every list has the first row's length (all
    triangles, all quads), else one row at a time."""
    uniform = _read_uniform_rows(body, offset, element, order)
    if uniform is not None:
        return uniform
    columns: dict[str, list] = {p.name: [] for p in element.properties}
    steps = []
    for prop in element.properties:
        steps.append((prop.name, np.dtype(order + prop.kind), None if prop.count_kind is None else np.dtype(order + prop.count_kind)))
    try:
        for _ in range(element.count):
            for prop_name, kind, count_kind in steps:
                if count_kind is None:
                    columns[prop_name].append(np.frombuffer(body, kind, 1, offset)[0])
                    offset += kind.itemsize
                else:
                    n = int(np.frombuffer(body, count_kind, 1, offset)[0])
                    offset += count_kind.itemsize
                    columns[prop_name].append(np.frombuffer(body, kind, n, offset).tolist())
                    offset += n * kind.itemsize
    except ValueError:
        raise UserError(f"{name}: the PLY data ends early (element {element.name!r}); the file is truncated") from None
    return columns, offset


def _read_uniform_rows(body: bytes, offset: int, element: _Element, order: str) -> tuple[dict[str, list], int] | None:
    lists = [p for p in element.properties if p.count_kind is not None]
    if len(lists) != 1 or element.count == 0:
        return None
    # the first row's list length, found by skipping the scalars before the list
    head = 0
    for prop in element.properties:
        if prop.count_kind is not None:
            break
        head += np.dtype(prop.kind).itemsize
    count_kind = np.dtype(order + lists[0].count_kind)
    if offset + head + count_kind.itemsize > len(body):
        return None
    n = int(np.frombuffer(body, count_kind, 1, offset + head)[0])
    fields = []
    for prop in element.properties:
        if prop.count_kind is None:
            fields.append((prop.name, order + prop.kind))
        else:
            fields += [("__count", count_kind), (prop.name, order + prop.kind, (n,))]
    dtype = np.dtype(fields)
    if offset + dtype.itemsize * element.count > len(body):
        return None
    rows = np.frombuffer(body, dtype=dtype, count=element.count, offset=offset)
    if not np.all(rows["__count"] == n):
        return None
    columns = {p.name: rows[p.name] for p in element.properties}
    return columns, offset + dtype.itemsize * element.count
