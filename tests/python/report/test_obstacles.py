"""Obstacle meshes against the solids they stand for: closed surfaces whose volume and extent
are the shape's (a polyhedron's volume by the divergence theorem, computed here)."""
import numpy as np
import pytest

from freeswing.plots.interactive.obstacles import _rpy, obstacle_mesh, obstacle_traces


def volume(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6


def closed(f):
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return np.all(counts == 2)


def test_box_rotated_and_placed():
    R = _rpy(*np.radians([10, -20, 30]))
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    v, f = obstacle_mesh({"shape": "box", "size": [2, 3, 4], "center": [1, -2, 5], "rpy_deg": [10, -20, 30]})
    assert closed(f) and abs(volume(v, f)) == pytest.approx(24)
    local = (v - [1, -2, 5]) @ R
    np.testing.assert_allclose(np.abs(local), np.broadcast_to([1, 1.5, 2], local.shape), atol=1e-12)


def test_sphere_cylinder_capsule_volumes():
    m = 24
    poly = m / 2 * np.sin(2 * np.pi / m)  # area of the m-gon inscribed in the unit circle
    v, f = obstacle_mesh({"kind": "cylinder", "radius": 0.5, "length": 2.0, "position": [0, 0, 1]})
    assert closed(f) and abs(volume(v, f)) == pytest.approx(poly * 0.25 * 2.0)
    assert v[:, 2].min() == pytest.approx(0) and v[:, 2].max() == pytest.approx(2)
    v, f = obstacle_mesh({"type": "sphere", "radius": 2.0, "center": [3, 3, 3]})
    assert closed(f) and np.linalg.norm(v - 3, axis=1) == pytest.approx(2.0)
    assert 0.9 * 4 / 3 * np.pi * 8 < abs(volume(v, f)) < 4 / 3 * np.pi * 8
    v, f = obstacle_mesh({"shape": "capsule", "radius": 1.0, "length": 2.0,
                          "pose": np.r_[np.c_[np.eye(3), [0, 0, 0]], [[0, 0, 0, 1]]]})
    assert closed(f) and v[:, 2].max() == pytest.approx(2.0)


@pytest.mark.parametrize("o, msg", [
    ({"shape": "cone", "radius": 1}, r"obstacles\[0\] \(x\)\.kind: expected box"),
    ({"shape": "box", "size": [1, 2]}, r"\.size: expected 3"),
    ({"shape": "box", "size": [1, -2, 1]}, r"\.size: side lengths must be > 0"),
    ({"shape": "sphere"}, r"\.radius: missing"),
    ({"shape": "cylinder", "radius": 1, "length": "long"}, r"\.length: expected a number"),
    ({"shape": "sphere", "radius": 1, "center": [0, np.nan, 0]}, r"\.center: expected 3 finite"),
])
def test_bad_obstacles_name_the_field(o, msg):
    with pytest.raises(ValueError, match=msg):
        obstacle_traces([{"name": "x", **o}])


def test_traces_share_a_legend_group():
    t = obstacle_traces([{"shape": "box", "size": [1, 1, 1], "center": [0, 0, 0], "name": "truss"},
                         {"shape": "sphere", "radius": 1, "center": [2, 0, 0]}])
    assert [x["name"] for x in t] == ["truss", "obstacle 2"]
    assert {x["legendgroup"] for x in t} == {"obstacles"} and all(x["type"] == "mesh3d" for x in t)


def test_scenario_form_and_summary_form_agree():
    """The scenario file's nested form gives the mesh of the summary's flat form."""
    R = _rpy(0.3, -0.2, 0.9)
    flat = [{"kind": "capsule", "center": [1, 2, 3], "radius": 0.5, "length": 2.0, "rotation": R},
            {"kind": "cylinder", "center": [0, 0, 1], "radius": 0.3, "length": 1.0, "rotation": R}]
    axis = R[:, 2]
    nested = [{"capsule": {"from": list(np.array([1, 2, 3]) - axis), "to": list(np.array([1, 2, 3]) + axis),
                           "radius": 0.5}},
              {"cylinder": {"center": [0, 0, 1], "radius": 0.3, "length": 1.0, "axis": list(axis)}}]
    for a, b in zip(flat, nested):
        va, fa = obstacle_mesh(a)
        vb, fb = obstacle_mesh(b)
        # the same solid (the frame about the axis may differ): same volume, same extent along it
        assert abs(volume(va, fa)) == pytest.approx(abs(volume(vb, fb)), rel=1e-9)
        np.testing.assert_allclose(np.ptp(va @ axis), np.ptp(vb @ axis), atol=1e-12)
    v, f = obstacle_mesh({"kind": "mesh", "bounds": [0, 0, 0, 1, 2, 3], "file": "m.stl"})
    assert closed(f) and abs(volume(v, f)) == pytest.approx(6)
    assert obstacle_traces([{"kind": "mesh", "bounds": [0, 0, 0, 1, 1, 1], "name": "m"}])[0]["name"] == "m (bounds)"
