"""Planar part model: built-ins, geometry against shapely, validation messages, JSON files."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from shapely.geometry import Polygon

from feedsim.errors import InputError
from feedsim.planar import PlanarPart, builtin_names, load_part, make_part
from feedsim.planar.validation import signed_area


@pytest.mark.parametrize("name", builtin_names())
def test_builtin_geometry_matches_shapely(name):
    part = load_part(name)
    assert isinstance(part, PlanarPart)
    assert part.name == name
    assert part.vertices.shape[1] == 2 and part.vertices.dtype == float
    assert signed_area(part.vertices) > 0  # outer boundary CCW
    assert all(signed_area(h) < 0 for h in part.holes)  # holes CW
    ref = Polygon(part.vertices, [h for h in part.holes])
    # area and centre of area are exact shoelace sums: agree with shapely to rounding
    assert part.area_m2 == pytest.approx(ref.area, rel=1e-12)
    assert np.allclose(part.centroid, [ref.centroid.x, ref.centroid.y], atol=1e-14)
    d = part.describe()
    assert d["name"] == name and d["symmetry_order"] == part.symmetry_order and d["area_m2"] > 0
    json.dumps(d)  # JSON-ready


def test_rectangles_follow_the_contract():
    for pct, name in ((10, "R10"), (20, "R20"), (30, "R30")):
        part = load_part(name)
        ext = np.ptp(part.vertices, axis=0)
        # a = (1 + pct/100) b along x, b = 0.02 m (contract); floats from exact products
        assert ext == pytest.approx([0.02 * (1 + pct / 100), 0.02], rel=1e-12)


@pytest.mark.parametrize(
    ("name", "order"), [("R10", 2), ("R30", 2), ("square", 4), ("triangle", 1), ("L", 1), ("T", 1), ("fig21", 1)]
)
def test_symmetry_order(name, order):
    assert load_part(name).symmetry_order == order


def test_symmetry_order_regular_polygons_and_holes():
    for k in (3, 5, 6):
        ring = [[math.cos(2 * math.pi * i / k), math.sin(2 * math.pi * i / k)] for i in range(k)]
        assert make_part("reg", ring).symmetry_order == k
    sq = [[-2, -2], [2, -2], [2, 2], [-2, 2]]
    centred = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
    off = [[0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [0.5, 1.5]]
    assert make_part("h", sq, [centred]).symmetry_order == 4
    assert make_part("h", sq, [off]).symmetry_order == 1  # an off-centre hole breaks the symmetry


def test_orientation_normalised():
    cw = [[0, 0], [0, 1], [2, 1], [2, 0]]
    part = make_part("cw", cw)
    assert signed_area(part.vertices) == pytest.approx(2.0)


@pytest.mark.parametrize(
    ("vertices", "holes", "message"),
    [
        ([[0, 0], [1, 0]], [], "polygon needs at least 3 vertices, got 2"),
        ([[0, 0], [1, 0], [2, 0]], [], "polygon has zero area (all vertices on one line)"),
        ([[0, 0], [1, 1], [1, 0], [0, 1]], [], "polygon is self-intersecting at vertex 2 (edge 0-1 meets edge 2-3)"),
        ([[0, 0], [4, 0], [4, 4], [4, 4], [0, 4]], [], "polygon has a repeated vertex 3 (same as vertex 2)"),
        ([[0, 0], [1, 0], [1, float("nan")]], [], "polygon vertex 2 has a non-finite coordinate (1, nan)"),
        ([[0, 0], [1, 0], [0, float("inf")]], [], "polygon vertex 2 has a non-finite coordinate (0, inf)"),
        ([[0, 0], [4, 0], [4, 4], [0, 4]], [[[1, 1], [5, 1], [5, 2]]], "hole 0 crosses or touches the outer boundary"),
        ([[0, 0], [4, 0], [4, 4], [0, 4]], [[[6, 6], [7, 6], [7, 7]]], "hole 0 lies outside the outer boundary"),
        (
            [[0, 0], [4, 0], [4, 4], [0, 4]],
            [[[1, 1], [2, 1], [2, 2]], [[1.5, 1.2], [3, 1.2], [3, 3]]],
            "holes 0 and 1 overlap or touch",
        ),
        (
            [[0, 0], [4, 0], [4, 4], [0, 4]],
            [[[1, 1], [2, 2], [2, 1], [1, 2]]],
            "hole 0 is self-intersecting at vertex 2",
        ),
    ],
)
def test_validation_messages(vertices, holes, message):
    with pytest.raises(InputError) as err:
        make_part("bad", vertices, holes, where="part file x.json")
    text = str(err.value)
    assert text.startswith(f"part file x.json: {message}")
    assert "\n" not in text


def test_self_intersection_names_the_vertex():
    # edge 2-3 runs from (4, 4) down through the bottom edge 0-1
    with pytest.raises(InputError, match=r"self-intersecting at vertex 2 \(edge 0-1 meets edge 2-3\)"):
        make_part("bad", [[0, 0], [4, 0], [4, 4], [2, -1], [0, 4]])


def test_json_file_round_trip(tmp_path):
    f = tmp_path / "bracket.json"
    verts = [[0, 0], [0.04, 0], [0.04, 0.01], [0.01, 0.01], [0.01, 0.03], [0, 0.03]]
    f.write_text(json.dumps({"name": "L2", "vertices": verts[::-1], "holes": []}))
    part = load_part(str(f))
    assert part.name == "L2"
    assert part.area_m2 == pytest.approx(load_part("L").area_m2, rel=1e-12)
    g = tmp_path / "noname.json"
    g.write_text(json.dumps({"vertices": verts}))
    assert load_part(str(g)).name == "noname"


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{", "malformed JSON"),
        ("[1, 2]", "expected a JSON object"),
        ('{"vertices": [[0, 0], [1, 0], [1, NaN]]}', "malformed JSON (non-finite number NaN)"),
        ('{"name": "x"}', "missing 'vertices'"),
        ('{"vertices": [[0, 0], [1, 0], [0, 1]], "hole": []}', "unknown field 'hole'"),
        ('{"vertices": [[0, 0], [1, 0], [0, "a"]]}', "polygon vertex 2: expected [x, y] numbers"),
        ('{"vertices": [[0,0],[1,1],[1,0],[0,1]]}', "polygon is self-intersecting at vertex 2"),
    ],
)
def test_json_file_errors(tmp_path, content, message):
    f = tmp_path / "x.json"
    f.write_text(content)
    with pytest.raises(InputError) as err:
        load_part(str(f))
    assert str(err.value).startswith(f"part file {f}: {message}")


def test_unknown_and_missing_parts(tmp_path):
    with pytest.raises(InputError, match=r"^unknown part 'foo' \(built-ins: R10, R20, R30, square"):
        load_part("foo")
    with pytest.raises(InputError, match="no such file"):
        load_part(str(tmp_path / "missing.json"))
    with pytest.raises(InputError, match="3-D mesh"):
        load_part("part.stl")
