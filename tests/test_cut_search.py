"""Choosing among cuts by score: the best is kept, and a failure naming a vertex is retried with
the cut through that vertex."""

from __future__ import annotations

from origamifab.errors import DesignError
from origamifab.mesh.cut_search import hint_vertices, search_cuts
from test_cut import check_disk, cube_quads, pyramid_disk


def on_cut(disk):
    return {v for e in disk.cut_edges for v in e}


def test_failures_naming_a_vertex_are_followed():
    mesh = pyramid_disk()  # uncut by default; vertex 16 is an ordinary interior vertex
    calls = []

    def score(disk):
        calls.append(disk)
        if 16 not in on_cut(disk):
            raise DesignError("no valid layout: conditions fail: (9) at edge 16-17; add a cut through vertex 16")
        return 1.0 / len(disk.cut_edges)

    result = search_cuts(mesh, score, max_trials=60)
    assert result.best is not None and 16 in on_cut(result.best)
    check_disk(mesh, result.best)
    assert result.efficiency == max(t.efficiency for t in result.trials if t.efficiency is not None)
    keys = [(d.cut_edges, d.root_face) for d in calls]
    assert len(set(keys)) == len(keys)  # no cut is scored twice
    # The hinted retries come after the fixed settings and the spread roots.
    first_hint = next(k for k, t in enumerate(result.trials) if t.settings["through"])
    assert all(t.error for t in result.trials[:first_hint])
    assert result.trials[first_hint].settings["through"] == (16,)
    assert len({t.settings["root"] for t in result.trials[:first_hint]}) > 1


def test_best_score_wins_and_budget_is_kept():
    mesh = cube_quads()
    result = search_cuts(mesh, lambda d: -len(d.cut_edges), max_trials=3)
    assert len(result.trials) <= 3
    assert result.efficiency == -min(t.n_cut_edges for t in result.trials)
    nothing = search_cuts(mesh, lambda d: (_ for _ in ()).throw(DesignError("no layout")), max_trials=2)
    assert len(nothing.trials) == 2
    assert nothing.best is None and all(t.error == "no layout" for t in nothing.trials)


def test_hint_vertices():
    assert hint_vertices(DesignError("x; add a cut through vertex 12 or choose another root")) == [12]
    assert hint_vertices(DesignError("(mesh vertex 3): add a cut through mesh vertex 3")) == [3]
    text = "conditions fail: (8) at vertex 81 (slack -0.1); (9) at edge 64-81; add a cut through vertex 7"
    assert hint_vertices(DesignError(text)) == [7, 81, 64]
    err = DesignError("whatever")
    err.vertices = (5, 7)
    assert hint_vertices(err) == [5, 7]


def test_search_refines_the_best_cut():
    import numpy as np

    from origamifab.mesh.cut import angle_defects
    from origamifab.mesh.topology import Topology
    from test_cut import torus

    mesh = torus(12, 6)
    curved = set(np.flatnonzero(np.abs(angle_defects(Topology(mesh))) > 0.2).tolist())

    def score(disk):  # the more strongly curved vertices on the cut, the better
        return len(curved & on_cut(disk)) / len(curved)

    short = search_cuts(mesh, score, max_trials=4)  # the distinct fixed settings only
    long = search_cuts(mesh, score, max_trials=30)
    assert long.efficiency > short.efficiency
    best = next(t for t in long.trials if t.efficiency == long.efficiency)
    assert best.settings["through"]  # found by refining, not among the fixed settings
    check_disk(mesh, long.best)


def test_roots_are_spread_and_a_given_root_is_kept():
    from origamifab.mesh.cut_search import diverse_roots
    from test_cut import torus

    mesh = torus(12, 6)
    roots = diverse_roots(mesh, 5)
    assert len(set(roots)) == 5 and all(0 <= r < mesh.n_faces for r in roots)
    failing = lambda d: (_ for _ in ()).throw(DesignError("no layout"))  # noqa: E731
    spread = search_cuts(mesh, failing, max_trials=30)
    assert {t.settings["root"] for t in spread.trials} - {None}  # other roots were tried
    kept = search_cuts(mesh, failing, max_trials=30, root=7)
    assert {t.settings["root"] for t in kept.trials} == {7}


def test_a_smooth_sphere_gets_a_cut_that_lays_out():
    """A finely tessellated sphere has no vertex past cut.SHARP_THRESHOLD: the cut settings that
    need one all give the same two-edge slit, which no layout fits; the settings that take the
    most curved vertices however little give longer cuts, and the design's default search (2
    trials at 320 faces) finds a valid layout."""
    import numpy as np
    import trimesh

    from origamifab.mesh.cut import CANDIDATE_SETTINGS, cut
    from origamifab.mesh.polymesh import PolyMesh
    from origamifab.origamizer.design import design

    sphere = trimesh.creation.icosphere(2)
    mesh = PolyMesh(np.asarray(sphere.vertices, float), [tuple(f) for f in sphere.faces.tolist()], name="ico2")
    sizes = {len(cut(mesh, **s).cut_edges) for s in CANDIDATE_SETTINGS}
    assert min(sizes) == 2 and max(sizes) > 10
    cp, report = design(mesh)
    assert len(report["cut_edges"]) > 2 and len(cp.faces) > mesh.n_faces


def test_a_capsule_whose_default_search_is_poor_searches_wider(tmp_path, monkeypatch):
    """A 128-face capsule (from an .obj file, as a user brings it): where the default search's 6
    trials give no valid layout or only one under POOR_EFFICIENCY (on one machine its 3-edge slit
    laid out at 5e-5 and nothing better came; here POOR_EFFICIENCY is raised above what they
    give), design searches wider_trials (31 at 128 faces) too and keeps the best of all; with
    max_trials given it keeps to those."""
    import trimesh

    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer import design as pipeline

    path = tmp_path / "capsule.obj"
    trimesh.creation.capsule(height=2.0, radius=1.0, count=[8, 8]).export(path)
    mesh = load_mesh(path)
    trials = pipeline.default_trials(mesh)
    assert trials < pipeline.WIDER_TRIALS < pipeline.wider_trials(mesh) == 31
    try:
        _, narrow = pipeline.design(mesh, max_trials=trials)
        best = narrow["efficiency"]
    except DesignError as exc:
        assert "failed too" in str(exc)
        best = 0.0
    monkeypatch.setattr(pipeline, "POOR_EFFICIENCY", max(2 * best, pipeline.POOR_EFFICIENCY))
    cp, wide = pipeline.design(mesh)
    assert trials < len(wide["cuts_tried"]) <= pipeline.wider_trials(mesh) + trials
    assert wide["efficiency"] >= best


def test_a_cut_is_swapped_where_no_setting_lays_out():
    """The regular tetrahedron (in _meshes' vertex order) laid out by no setting's cut: its paths
    of three edges lay out in one handedness only, and every setting and root gave the other.
    Then the cuts one edge swap away are tried (each a spanning tree one edge from a failed cut),
    and one of them lays out."""
    import itertools

    from _meshes import tetrahedron

    from origamifab.mesh.cut import cut
    from origamifab.mesh.cut_search import _swaps
    from origamifab.mesh.topology import Topology
    from origamifab.origamizer.solve import solve

    mesh = tetrahedron()
    path = cut(mesh, given=[(0, 2), (0, 3), (1, 2)], root=0)  # 3-0-2-1, one that fails
    swaps = _swaps(Topology(mesh), [(path, {"root": 0})])
    assert len(swaps) == 7 and len({s["given"] for s in swaps}) == 7  # 2 + 3 + 2 ways to join the pieces
    for s in swaps:
        edges = set(s["given"])
        assert len(edges - set(path.cut_edges)) == 1 and len(edges) == 3
        assert len(set(itertools.chain(*edges))) == 4  # three edges on four vertices: a spanning tree
        check_disk(mesh, cut(mesh, **s))
    result = search_cuts(mesh, lambda disk: solve(disk).report["efficiency"], max_trials=12)
    assert result.best is not None and result.efficiency > 0.16
    first = next(k for k, t in enumerate(result.trials) if t.efficiency is not None)
    assert "given" in result.trials[first].settings and all(t.error for t in result.trials[:first])


def test_round_robin():
    from origamifab.mesh.cut_search import _alternating

    assert _alternating([1, 2, 3], ["a"], ["x", "y"]) == [1, "a", "x", 2, "y", 3]
    assert _alternating([], [4]) == [4] and _alternating() == []


def test_the_refinement_tries_the_plain_cut_with_one_more_path():
    """Where a mesh has more trials than the refinement's neighbours and swaps, the plain cut
    (CANDIDATE_SETTINGS[0]) with one more path, through an interior vertex off it, is tried for
    vertices in farthest-point order (on the bunny such cuts lay out up to 0.177 where the
    default search gives 0.124). Here the score rewards only the cut through the vertex
    farthest from the plain cut, which no setting, neighbour or swap gives."""
    import numpy as np
    import trimesh

    from origamifab.mesh.cut import CANDIDATE_SETTINGS, cut
    from origamifab.mesh.cut_search import _interior_defects, _one_paths
    from origamifab.mesh.polymesh import PolyMesh
    from origamifab.mesh.topology import Topology

    box = trimesh.creation.box().subdivide()
    mesh = PolyMesh(np.asarray(box.vertices, float), [tuple(f) for f in box.faces.tolist()], name="box")
    plain = cut(mesh, **CANDIDATE_SETTINGS[0])
    paths = _one_paths(mesh, plain, _interior_defects(Topology(mesh)), None, 48)
    through = [p["through"][0] for p in paths]
    assert len(set(through)) == len(through) > 5 and not set(through) & on_cut(plain)
    chosen = sorted(on_cut(plain))
    far = []
    for v in through:  # each the farthest from the cut and those before it
        far.append(np.linalg.norm(mesh.vertices[chosen] - mesh.vertices[v], axis=1).min())
        chosen.append(v)
    assert all(a >= b - 1e-9 for a, b in zip(far, far[1:]))
    for p in paths:
        disk = cut(mesh, **p)
        assert p["through"][0] in on_cut(disk)
        check_disk(mesh, disk)

    target = cut(mesh, **paths[0]).cut_edges
    result = search_cuts(mesh, lambda disk: 2.0 if disk.cut_edges == target else 1.0, max_trials=200)
    found = next(k for k, t in enumerate(result.trials) if t.efficiency == 2.0)
    assert result.trials[found].settings["through"] == paths[0]["through"]
    assert any("given" in t.settings for t in result.trials[:found])  # after swaps of the best cut
