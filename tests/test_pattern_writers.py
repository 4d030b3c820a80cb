"""SVG (Origami Simulator's conventions) and DXF (ezdxf, mm, one layer per assignment) writers."""

import xml.etree.ElementTree as ET
from collections import Counter

import numpy as np
import pytest

from crease_layouts import bent_grid, exploded_layout
from origamifab.errors import UserError
from origamifab.origamizer.crease import crease
from origamifab.pattern.writers import write_pattern
from origamifab.pattern.fold import read_fold

SVG_NS = "{http://www.w3.org/2000/svg}"
COLOUR = {"#000": "B", "#f00": "M", "#00f": "V", "#ff0": "F"}


@pytest.fixture(scope="module")
def cp():
    mesh, uv = bent_grid(-60.0, 3)
    return crease(exploded_layout(mesh, uv, k=0.25, r=0.8))


def seg_key(p, q, nd=4):
    a, b = tuple(np.round(p, nd)), tuple(np.round(q, nd))
    return (a, b) if a <= b else (b, a)


def pattern_segments(cp):
    out = {}
    for (a, b), kind, angle in zip(cp.edges, cp.assignment, cp.fold_angle):
        out[seg_key(cp.vertices[a], cp.vertices[b])] = (kind, angle)
    return out


def test_svg_for_origami_simulator(cp, tmp_path):
    path = tmp_path / "p.svg"
    write_pattern(cp, path)
    root = ET.parse(path).getroot()
    assert root.tag == SVG_NS + "svg"
    assert root.get("width").endswith("mm") and root.get("height").endswith("mm")
    w, h = float(root.get("width")[:-2]), float(root.get("height")[:-2])
    assert [float(v) for v in root.get("viewBox").split()] == pytest.approx([0, 0, w, h])
    lines = root.findall(SVG_NS + "line")  # direct children: the simulator reads no groups
    assert len(lines) == len(cp.edges)
    xmin, ymin, xmax, ymax = cp.bounds()
    want = pattern_segments(cp)
    for line in lines:
        kind = COLOUR[line.get("stroke")]
        # back to pattern coordinates: y flipped so the drawing is the front view
        p = np.array([float(line.get("x1")) + xmin, ymax - float(line.get("y1"))])
        q = np.array([float(line.get("x2")) + xmin, ymax - float(line.get("y2"))])
        got_kind, angle = want[seg_key(p, q)]
        assert got_kind == kind
        opacity = float(line.get("opacity"))
        expected = abs(angle) / 180 if kind in "MV" else 1.0
        assert opacity == pytest.approx(expected, abs=1e-6)
    assert Counter(COLOUR[l.get("stroke")] for l in lines) == Counter(cp.assignment)


def test_dxf_layers_units_and_lines(cp, tmp_path):
    import ezdxf

    path = tmp_path / "p.dxf"
    write_pattern(cp, path)
    doc = ezdxf.readfile(path)
    assert not doc.audit().has_errors
    assert doc.header["$INSUNITS"] == 4
    layer_of = {"M": "MOUNTAIN", "V": "VALLEY", "B": "OUTLINE", "F": "FLAT"}
    for kind in set(cp.assignment):
        assert layer_of[kind] in doc.layers
    lines = list(doc.modelspace().query("LINE"))
    assert len(lines) == len(cp.edges)
    want = pattern_segments(cp)
    for line in lines:
        p, q = np.array(line.dxf.start)[:2], np.array(line.dxf.end)[:2]
        kind, _ = want[seg_key(p, q)]
        assert line.dxf.layer == layer_of[kind]


def test_fold_round_trip_keeps_molecules(cp, tmp_path):
    path = tmp_path / "p.fold"
    write_pattern(cp, path)
    back = read_fold(path)
    assert back.face_kind == cp.face_kind and back.face_molecule == cp.face_molecule
    np.testing.assert_array_equal(back.vertices, cp.vertices)
    np.testing.assert_array_equal(back.folded, cp.folded)


def test_unknown_suffix_is_a_user_error(cp, tmp_path):
    with pytest.raises(UserError, match=r"\.fold, \.svg or \.dxf"):
        write_pattern(cp, tmp_path / "p.pdf")
    assert not list(tmp_path.iterdir())


def test_outputs_get_the_usual_file_mode(cp, tmp_path):
    """Atomic writing goes through a private temporary file; the result has the umask's mode."""
    import os
    import stat

    mask = os.umask(0o022)
    try:
        for suffix in (".fold", ".svg", ".dxf"):
            write_pattern(cp, tmp_path / f"p{suffix}")
            assert stat.S_IMODE(os.stat(tmp_path / f"p{suffix}").st_mode) == 0o644
    finally:
        os.umask(mask)
