"""The confined scene: the pressure on the lateral surface, the hydrostatic state, p = 0."""
import numpy as np
import pytest

from jcfpm.params import validate_params
from jcfpm.scenes import run_test
from jcfpm.scenes.confined import cancel_moments, surface_forces


@pytest.fixture(scope="module")
def small():
    from conftest import read_reference

    return read_reference("pack_small_r1.0mm.txt")


def test_surface_forces_sum_to_the_pressure_on_the_lateral_area(small):
    pos, rad, _ = small
    f = np.zeros_like(pos)
    p = 2e6
    n = surface_forces(pos, rad, p, "cylinder", f)
    loaded = np.flatnonzero(np.any(f != 0, axis=1))
    assert len(loaded) == n > 100
    rho = np.hypot(pos[:, 0], pos[:, 1])
    # inward, radial, on spheres at the outside
    assert np.all(np.sum(f[loaded, :2] * pos[loaded, :2], axis=1) < 0)
    assert np.min(rho[loaded] + rad[loaded]) > 0.8 * np.max(rho + rad)  # the outer shell (D = 20 radii here)
    # total radial force = p * lateral area, no net force
    h = np.ptp(pos[:, 2]) + 2 * rad.max()
    r_out = np.mean((rho + rad)[loaded])
    radial = -np.sum(np.sum(f[loaded, :2] * pos[loaded, :2], axis=1) / rho[loaded])
    assert radial == pytest.approx(p * 2 * np.pi * r_out * h, rel=0.03)
    assert np.allclose(f.sum(axis=0), 0.0, atol=1e-9 * p * r_out * h)


def test_moment_correction_cancels_tilting_and_twisting_without_a_net_force(small):
    """Box loads on each face's outermost spheres sit at uneven offsets: without the M_z term they
    spun a 10 x 10 x 20 mm box about its axis (quick profile: Poisson's ratio -272)."""
    pos, rad, _ = small
    f = np.zeros_like(pos)
    surface_forces(pos, rad, 1e6, "box", f)
    f[np.argmax(pos[:, 2]), 2] = -5.0  # a layer force off the axis tilts it too
    f[np.argmin(pos[:, 2]), 2] = 5.0
    r = pos - pos.mean(axis=0)
    scale = np.abs(f).sum() * np.ptp(pos)
    assert np.abs(np.sum(np.cross(r, f), axis=0))[2] > 1e-4 * scale  # the uncorrected loads twist
    cancel_moments(pos, f)
    assert np.allclose(np.sum(np.cross(r, f), axis=0), 0.0, atol=1e-12 * scale)
    assert np.allclose(f.sum(axis=0), 0.0, atol=1e-12 * np.abs(f).sum())


def test_zero_pressure_is_the_uniaxial_test(small):
    pos, rad, attrs = small
    a = run_test(pos, rad, validate_params(dict(threads=1, max_strain=8e-4)), attrs)
    b = run_test(pos, rad, validate_params(dict(threads=1, max_strain=8e-4, scene="confined")), attrs)
    assert b["attrs"]["scene"] == "confined"
    assert np.array_equal(a["history"]["stress"], b["history"]["stress"])
    assert np.array_equal(a["final"]["positions"], b["final"]["positions"])


def test_elastic_specimen_under_pressure_alone_reaches_the_hydrostatic_state(small):
    """Unbreakable bonds, p = 1 MPa, stopped at the end of the hydrostatic phase: the all-contact
    axial virial equals p, the interior lateral stress (Love-Weber, central volume) is p within the
    sampling of a small volume, shear vanishes.  (The central volume's axial stress exceeds p on this 20-radius specimen for the
    reason it exceeds the platen stress in the uniaxial test: its looser outer shell carries less.)"""
    pos, rad, attrs = small
    p = 1e6
    prm = validate_params(dict(threads=1, scene="confined", confining_pressure=p, tensile_strength=1e12,
                               cohesion=1e12, max_steps=900))
    res = run_test(pos, rad, prm, attrs)
    h, at = res["history"], res["attrs"]
    assert at["status"] == "max_steps" and at["hydrostatic_steps"] > 900  # still hydrostatic
    assert at["broken_tensile"] + at["broken_shear"] == 0
    # the all-contact axial virial is the applied stress (measured 1.000 p)
    assert h["lw_stress_zz_all"][-1] == pytest.approx(p, rel=0.01)
    # the central volume (a fifth of the radius of this 20-radius specimen holds ~50 spheres): lateral
    # stress 1.06 p (xx 1.12, yy 1.00 measured); on the 50 x 100 mm cylinder see docs/confinement.md
    assert h["lateral_stress"][-1] == pytest.approx(p, rel=0.1)
    # the force carried across the two axial mid-planes over their area: p by the balance of each
    # half-specimen (measured 0.996 p); the central volume's excess is where the load goes, not more load
    assert h["lateral_stress_section"][-1] == pytest.approx(p, rel=0.01)
    for k in ("lw_stress_xy", "lw_stress_yz", "lw_stress_zx"):
        assert abs(h[k][-1]) < 0.1 * p  # measured up to 0.07 p in this small volume
    # at rest: the hold phase has damped the ramp out (kinetic energy / elastic energy)
    assert h["kinetic_energy"][-1] < 1e-4 * h["elastic_energy"][-1]
    assert np.all(h["strain"] == 0.0)  # strains count from the start of the axial phase
