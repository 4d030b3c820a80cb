"""`origamifab info`: the examples' documented counts, the text and JSON forms, and every broken
file as one line on stderr with exit status 2."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from _meshes import BROKEN_OBJ, cube, grid, obj_text
from origamifab.cli import main
from origamifab.errors import UserError

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def documented_counts() -> dict[str, dict[str, str]]:
    """The table in examples/README.md: file -> column -> cell."""
    rows = [line for line in (EXAMPLES / "README.md").read_text().splitlines() if line.startswith("|")]
    header = [cell.strip() for cell in rows[0].strip("|").split("|")]
    table = {}
    for row in rows[2:]:
        cells = [cell.strip() for cell in row.strip("|").split("|")]
        table[cells[0]] = dict(zip(header, cells))
    return table


def run(*args: str):
    return CliRunner().invoke(main, list(args))


def test_every_example_is_documented():
    meshes = sorted(p.name for p in EXAMPLES.iterdir() if p.suffix in (".obj", ".off", ".stl", ".ply", ".glb"))
    assert meshes == sorted(documented_counts())
    assert "bunny.obj" in meshes and len(meshes) >= 6


@pytest.mark.parametrize("name", sorted(documented_counts()))
def test_info_json_matches_examples_readme(name):
    doc = documented_counts()[name]
    result = run("info", str(EXAMPLES / name), "--json")
    assert result.exit_code == 0, result.output
    info = json.loads(result.stdout)
    assert info["vertices"] == int(doc["vertices"])
    assert info["edges"] == int(doc["edges"])
    assert info["faces"] == int(doc["faces"])
    assert info["euler"] == int(doc["euler"])
    assert info["genus"] == int(doc["genus"])
    assert info["closed"] == (doc["closed"] == "yes")
    loops = re.fullmatch(r"(\d+)(?: \((\d+) edges\))?", doc["boundary loops"])
    assert info["boundary_loops"] == int(loops.group(1))
    if loops.group(2):
        assert info["boundary_edges"] == int(loops.group(2))
    names = {"triangles": "3", "quads": "4"}
    sizes = {}
    for part in doc["face sizes"].split(", "):
        count, kind = part.split()
        sizes[names[kind]] = int(count)
    assert info["face_sizes"] == sizes
    assert info["warnings"] == []  # the examples need no repair
    assert info["euler"] == info["vertices"] - info["edges"] + info["faces"]
    assert info["area"] > 0 and all(a < b for a, b in zip(info["bbox"]["min"], info["bbox"]["max"]))


def test_info_json_has_the_issue_keys(tmp_path):
    result = run("info", str(EXAMPLES / "torus.obj"), "--json")
    info = json.loads(result.stdout)
    for key in ("vertices", "edges", "faces", "face_sizes", "boundary_loops", "euler", "genus", "closed", "area", "bbox", "warnings"):
        assert key in info
    assert info["genus"] == 1 and info["closed"] is True


def test_info_text():
    result = run("info", str(EXAMPLES / "bump.obj"))
    assert result.exit_code == 0
    text = result.stdout
    assert text.splitlines()[0] == "bump.obj"
    for expected in ("vertices      81", "edges         144", "faces         64 (64 quads)",
                     "boundary      1 loop (32 edges)", "euler         1", "genus         0"):
        assert expected in text
    closed = run("info", str(EXAMPLES / "torus.obj")).stdout
    assert "none (closed surface)" in closed and "genus         1" in closed


def test_info_text_shows_repairs(tmp_path):
    g = grid(2, 2, z=lambda x, y: 0.3 * x * y)
    path = tmp_path / "twisted.obj"
    path.write_text(obj_text(g.vertices, g.faces))
    result = run("info", str(path))
    assert result.exit_code == 0
    assert "note: split 4 non-planar polygons into 8 triangles" in result.stdout
    data = json.loads(run("info", str(path), "--json").stdout)
    assert data["faces"] == 8 and data["face_sizes"] == {"3": 8} and len(data["warnings"]) == 1


def _assert_one_line_error(result, pattern: str) -> None:
    assert result.exit_code == 2, (result.exit_code, result.output)
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("origamifab: error: ")
    assert re.search(pattern, lines[0]), lines[0]
    assert "Traceback" not in result.output and result.stdout == ""


@pytest.mark.parametrize("case", sorted(BROKEN_OBJ))
def test_broken_obj_through_cli(tmp_path, case):
    text, pattern = BROKEN_OBJ[case]
    path = tmp_path / f"{case}.obj"
    path.write_text(text)
    _assert_one_line_error(run("info", str(path)), pattern)
    _assert_one_line_error(run("info", str(path), "--json"), pattern)


@pytest.mark.parametrize(
    "name, content, pattern",
    [
        ("mesh.xyz", b"1 2 3\n", r"unknown mesh format"),
        ("empty.stl", b"", r"the file is empty"),
        ("junk.glb", b"glTF\x02\x00\x00\x00garbage", r"cannot read it as GLB"),
        ("short.off", b"OFF\n10 7 0\n0 0 0\n", r"truncated"),
        ("binary.obj", bytes(range(256)), r"not a text OBJ"),
    ],
)
def test_broken_files_of_other_kinds_through_cli(tmp_path, name, content, pattern):
    path = tmp_path / name
    path.write_bytes(content)
    _assert_one_line_error(run("info", str(path)), pattern)


def test_missing_file_through_cli(tmp_path):
    _assert_one_line_error(run("info", str(tmp_path / "absent.obj")), r"no such file")


def test_component_option(tmp_path):
    text, _ = BROKEN_OBJ["components"]
    path = tmp_path / "two.obj"
    path.write_text(text)
    data = json.loads(run("info", str(path), "--json", "--component", "largest").stdout)
    assert data["faces"] == 1 and any("kept component 0 of 2" in w for w in data["warnings"])
    second = json.loads(run("info", str(path), "--json", "--component", "1").stdout)
    assert second["faces"] == 1 and second["face_sizes"] in ({"3": 1}, {"4": 1})
    assert {data["vertices"], second["vertices"]} == {3, 4}
    _assert_one_line_error(run("info", str(path), "--component", "2"), r"component 2 does not exist")
    bad = run("info", str(path), "--component", "big")
    assert bad.exit_code == 2 and "--component" in bad.stderr


def test_debug_shows_the_exception(tmp_path):
    path = tmp_path / "flat.obj"
    path.write_text(BROKEN_OBJ["zero-area"][0])
    result = run("--debug", "info", str(path))
    assert result.exit_code != 0 and isinstance(result.exception, UserError)


def test_real_process_one_line_on_stderr(tmp_path):
    path = tmp_path / "bad.obj"
    path.write_text(BROKEN_OBJ["non-manifold-edge"][0])
    proc = subprocess.run([sys.executable, "-m", "origamifab", "info", str(path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "edge (0, 1) is shared by 3 faces" in proc.stderr
    ok = subprocess.run([sys.executable, "-m", "origamifab", "info", str(EXAMPLES / "cube.obj"), "--json"],
                        capture_output=True, text=True, timeout=60)
    assert ok.returncode == 0 and json.loads(ok.stdout)["faces"] == cube().n_faces
