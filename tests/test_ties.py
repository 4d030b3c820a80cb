"""mesh.ties: values equal in exact arithmetic compare equal after rounding, whatever their last bits."""

from __future__ import annotations

import math

import numpy as np
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from origamifab.mesh.cut import angle_defects
from origamifab.mesh.polymesh import PolyMesh
from origamifab.mesh.ties import TIE, rounded, rounded_value
from origamifab.mesh.topology import Topology

finite = st.floats(-1e6, 1e6, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(finite, min_size=1, max_size=40), st.floats(TIE, 1e-3), st.randoms(use_true_random=False))
def test_rounded_values_are_multiples_of_a_power_of_two_and_sum_exactly(values, fraction, random):
    """As the cut rounds its edge costs: to a fraction (at least TIE) of the largest."""
    v = np.array(values)
    unit = fraction * max(float(np.abs(v).max()), 1.0)
    r = rounded(v, unit)
    step = 2.0 ** math.floor(math.log2(unit))
    assert step <= unit < 2 * step
    assert (np.abs(r - v) <= step / 2 * (1 + 1e-12) + 1e-300).all()
    assert (r / step == np.round(r / step)).all()
    order = list(range(len(r)))
    random.shuffle(order)
    assert sum(r.tolist()) == sum(r[order].tolist())  # exact in any order: path lengths tie


@given(st.floats(1e-300, 1e300) | st.floats(-1e300, -1e-300))
def test_a_rounded_value_keeps_about_40_bits(x):
    assert abs(rounded_value(x) - x) <= TIE * abs(x)
    assert rounded_value(rounded_value(x)) == rounded_value(x)


def test_a_noisy_symmetric_meshs_vertices_tie():
    """An icosahedron's twelve vertices have the same angle defect in exact arithmetic; with 4e-16
    relative noise on the coordinates (another CPU's last bits, as it were) they still compare
    equal, so the cut takes the same ones on every machine."""
    ico = trimesh.creation.icosahedron()
    for seed in range(5):
        noise = 1 + np.random.default_rng(seed).uniform(-4e-16, 4e-16, ico.vertices.shape)
        mesh = PolyMesh(ico.vertices * noise, [tuple(f) for f in ico.faces.tolist()])
        defect = angle_defects(Topology(mesh))
        assert len(set(defect.tolist())) == 1
        assert abs(defect[0] - 4 * math.pi / 12) < 1e-12
