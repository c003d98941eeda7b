"""The boundary estimate of a sweep on synthetic verdict tables
(python/granshear/sweep_boundary.py): all stable, all unstable, a clean bracket, mixed seeds at
the boundary, non-monotone seeds, and the comparison with the theory's N_c. Run by ctest
(sweep_boundary_py) through pytest."""
import math
import sys
from pathlib import Path

sys.path.append(str(Path(__file__).resolve().parents[2] / "python"))  # after PYTHONPATH

from granshear.sweep_boundary import (PointVerdict, boundary_bracket,  # noqa: E402
                                      compare_with_theory)


def line(*rows):
    return [PointVerdict(N=n, analysed=a, unstable=u) for n, a, u in rows]


def test_clean_bracket_and_geometric_mean():
    b = boundary_bracket(line((500, 2, 0), (2048, 2, 0), (4000, 2, 2), (13500, 1, 1)))
    assert b.kind == "bracket" and b.monotone
    assert (b.N_stable, b.N_unstable) == (2048, 4000)
    assert (b.lower, b.upper) == (2048, 4000)
    assert math.isclose(b.estimate, math.sqrt(2048 * 4000), rel_tol=1e-15)
    assert compare_with_theory(b, 3000)[0] == "agrees"
    assert compare_with_theory(b, 1000)[0] == "theory-below"
    assert compare_with_theory(b, 9000)[0] == "theory-above"


def test_all_stable_is_a_lower_bound():
    b = boundary_bracket(line((500, 2, 0), (4000, 1, 0), (32000, 2, 0)))
    assert b.kind == "above"
    assert b.lower == 32000 and math.isnan(b.upper) and math.isnan(b.estimate)
    assert math.isnan(b.N_unstable)
    # the theory's N_c below the largest stable N disagrees; above it is consistent
    assert compare_with_theory(b, 6.0e4)[0] == "agrees"
    assert compare_with_theory(b, 2.0e3)[0] == "theory-below"


def test_all_unstable_is_an_upper_bound():
    b = boundary_bracket(line((4000, 2, 2), (13500, 1, 1)))
    assert b.kind == "below"
    assert b.upper == 4000 and math.isnan(b.lower) and math.isnan(b.estimate)
    assert compare_with_theory(b, 2100)[0] == "agrees"
    assert compare_with_theory(b, 5000)[0] == "theory-above"


def test_mixed_seeds_lie_inside_the_bracket():
    b = boundary_bracket(line((2048, 2, 0), (2916, 2, 1), (4000, 2, 2)))
    assert b.kind == "bracket" and b.monotone
    assert b.mixed_N == [2916]
    assert (b.lower, b.upper) == (2048, 4000)
    pts = line((2916, 2, 1))
    assert pts[0].verdict == "mixed" and pts[0].fraction == 0.5


def test_mixed_point_bounds_an_all_stable_line_from_above():
    b = boundary_bracket(line((2048, 2, 0), (6912, 2, 1)))
    assert b.kind == "bracket" and b.monotone
    assert (b.lower, b.upper) == (2048, 6912)


def test_non_monotone_seeds_are_flagged_not_dropped():
    # stable at 6912 above an unstable 4000: the bracket spans the overlap, flagged
    b = boundary_bracket(line((2048, 2, 0), (4000, 2, 2), (6912, 2, 0), (13500, 2, 2)))
    assert not b.monotone
    assert (b.N_stable, b.N_unstable) == (6912, 4000)
    assert (b.lower, b.upper) == (4000, 6912)
    assert math.isclose(b.estimate, math.sqrt(4000 * 6912))
    # a mixed point below the largest stable one is non-monotone too
    b2 = boundary_bracket(line((864, 2, 1), (2048, 2, 0), (4000, 2, 2)))
    assert not b2.monotone


def test_unanalysed_points_do_not_count():
    b = boundary_bracket(line((500, 0, 0), (4000, 0, 0)))
    assert b.kind == "none" and b.points == 0
    assert compare_with_theory(b, 3000)[0] == "no-data"
    b = boundary_bracket(line((500, 0, 0), (2048, 2, 0), (4000, 2, 2)))
    assert b.points == 2 and (b.lower, b.upper) == (2048, 4000)


def test_only_mixed_points():
    b = boundary_bracket(line((2048, 2, 1), (4000, 3, 1)))
    assert b.kind == "mixed-only" and (b.lower, b.upper) == (2048, 4000)


def test_no_theory_boundary():
    b = boundary_bracket(line((500, 2, 0)))
    assert compare_with_theory(b, math.inf)[0] == "no-theory-boundary"
    assert compare_with_theory(b, math.nan)[0] == "no-theory-boundary"


def test_no_theory_boundary_names_the_direction():
    b = boundary_bracket(line((500, 2, 0)))
    assert compare_with_theory(b, math.inf)[1].endswith("along z at any N")
    assert compare_with_theory(b, math.inf, "y")[1].endswith("along y at any N")
