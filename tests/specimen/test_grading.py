"""Graded packings (jcfpm.specimen.grading): the radii follow the grading curve by mass, Fuller's formula, the
sieve file's checks, and a graded random packing."""
import numpy as np
import pytest

from jcfpm.errors import InputError
from jcfpm.specimen import make_packing
from jcfpm.specimen.grading import fuller, grading_radii, mean_radius, read_grading


def _mass_passing(radii, d):
    """Share of the volume of spheres of diameter below ``d``."""
    v = radii ** 3
    return float(v[2 * radii < d].sum() / v.sum())


def test_quantile_radii_follow_the_grading_by_mass_at_every_sieve():
    d = np.array([1e-3, 2e-3, 4e-3, 8e-3])
    p = np.array([0.0, 0.3, 0.7, 1.0])
    r = grading_radii(d, p, 20000)
    assert np.all(np.diff(r) <= 0) and r.max() <= 4e-3 and r.min() >= 0.5e-3  # largest first, inside the curve
    for dk, pk in zip(d[1:-1], p[1:-1]):
        assert _mass_passing(r, dk) == pytest.approx(pk, abs=0.005)
    assert r.mean() == pytest.approx(mean_radius(d, p), rel=1e-3)
    assert np.array_equal(r, grading_radii(d, p, 20000))  # deterministic


def test_fuller_curve():
    d, p = fuller(0.5, 4e-3, 1e-3)
    assert d[0] == 1e-3 and d[-1] == pytest.approx(4e-3) and p[0] == 0 and p[-1] == 1
    mid = np.searchsorted(d, 2e-3)
    x = d[mid]
    assert p[mid] == pytest.approx(((x / 4e-3) ** 0.5 - 0.5) / 0.5)
    with pytest.raises(InputError, match="d_min must be below d_max"):
        fuller(0.5, 1e-3, 2e-3)
    with pytest.raises(InputError, match="fuller"):
        fuller(-1, 4e-3, 1e-3)


def test_sieve_file_is_read_and_its_errors_name_the_line(tmp_path):
    f = tmp_path / "sieve.csv"
    f.write_text("# a concrete sand\nsize [m],passing [-]\n0.001,0\n0.002,0.4\n0.004,1\n")
    d, p = read_grading(f)
    assert np.array_equal(d, [0.001, 0.002, 0.004]) and np.array_equal(p, [0, 0.4, 1])
    bad = {"size [mm],passing [-]\n1,0\n2,1\n": "unit",
           "size [m],passing [-]\n0.001,0\n0.002,0.6\n0.003,0.5\n0.004,1\n": "must not decrease",
           "size [m],passing [-]\n0.001,0.1\n0.002,1\n": "from 0 at the smallest",
           "size [m],passing [-]\n0.001,0\n0.002,x\n": ":3: not numeric",
           "diameter,fraction\n0.001,0\n": "header"}
    for text, msg in bad.items():
        f.write_text(text)
        with pytest.raises(InputError, match=msg):
            read_grading(f)


def test_graded_random_packing_has_the_curves_radii_and_records_it():
    d, p = fuller(0.5, 4e-3, 2e-3)
    pos, rad, at = make_packing("random", None, seed=1, shape="box", box=(0.02, 0.02, 0.04), grading=(d, p))
    assert rad.min() >= 1e-3 * (1 - 1e-12) and rad.max() <= 2e-3 * (1 + 1e-12)
    assert at["d_min"] == 2e-3 and at["d_max"] == pytest.approx(4e-3) and at["radius"] == pytest.approx(mean_radius(d, p))
    assert np.allclose(at["grading_passing"], p)
    pos2, rad2, _ = make_packing("random", None, seed=1, shape="box", box=(0.02, 0.02, 0.04), grading=(d, p))
    assert np.array_equal(pos, pos2) and np.array_equal(rad, rad2)
    with pytest.raises(InputError, match="takes no grading"):
        make_packing("rsa", None, seed=1, grading=(d, p))
    with pytest.raises(InputError, match="give one"):
        make_packing("random", 1e-3, seed=1, grading=(d, p))
