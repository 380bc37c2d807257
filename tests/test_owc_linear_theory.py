"""The linear, inviscid chamber (workflows/analysis/owc_matched_eigenfunctions.py): the dispersion roots it
expands in, energy conservation, and two limits with closed-form answers."""
from __future__ import annotations

import math

import numpy as np
import pytest

from workflows.analysis.dispersion import G, evanescent_wavenumbers, wavenumber
from workflows.analysis.owc_matched_eigenfunctions import linear_chamber_response


@pytest.mark.parametrize("period", [2.0, 7.0, 30.0])
def test_evanescent_roots_solve_the_dispersion_relation_one_per_branch(period: float) -> None:
    omega, h = 2 * math.pi / period, 10.0
    kappa = evanescent_wavenumbers(omega, h, 50)
    np.testing.assert_allclose(-G * kappa * np.tan(kappa * h), omega**2, rtol=1e-9)
    n = np.arange(1, 51)
    assert np.all(((n - 0.5) * np.pi < kappa * h) & (kappa * h < n * np.pi))


@pytest.mark.parametrize("period", [4.0, 7.0, 9.0, 12.0])
def test_the_lossless_chamber_reflects_everything(period: float) -> None:
    assert linear_chamber_response(period).reflection == pytest.approx(1.0, abs=1e-9)


def test_without_the_wall_the_flume_is_a_standing_wave_against_the_back_wall() -> None:
    # a wall 1 cm thick reaching 1 cm under the surface barely disturbs the wave: at the chamber's centre,
    # b/2 from the back wall, the standing wave has 2|cos(k b/2)| of the incident amplitude and lags the
    # incident wave at the wall's seaward face by k (b + w)
    for period in (5.0, 7.0, 10.0):
        k = wavenumber(2 * math.pi / period, 10.0)
        r = linear_chamber_response(period, draft=0.01, wall_thickness=0.01)
        assert r.K == pytest.approx(2 * abs(math.cos(k * 5.0)), rel=2e-3)
        assert r.phi_deg == pytest.approx(math.degrees(k * 10.01), abs=0.1)


def test_long_waves_raise_the_chamber_with_the_sea_at_twice_their_amplitude() -> None:
    r = linear_chamber_response(200.0)
    assert r.K == pytest.approx(2.0, rel=2e-3) and abs(r.phi_deg) < 3.0


def test_the_canonical_chamber_converges_with_the_number_of_modes() -> None:
    # the lip's corners make the series converge slowly (about as 1/modes): K 1.8804 / 1.8732 / 1.8715 /
    # 1.8702 / 1.8696 with 10 / 20 / 30 / 60 / 120 modes
    coarse, fine = linear_chamber_response(7.0), linear_chamber_response(7.0, modes=120)
    assert coarse.K == pytest.approx(fine.K, rel=1e-3)
    assert coarse.phi_deg == pytest.approx(fine.phi_deg, abs=0.2)
    # lossless linear theory: eta_out is exactly in phase or in antiphase with eta_in (the premise)
    assert min(abs(fine.phi_out_in_deg), abs(abs(fine.phi_out_in_deg) - 180.0)) < 1e-6


@pytest.mark.parametrize("kwargs, name", [({"draft": 10.0}, "draft"), ({"period": -1.0}, "period"),
                                          ({"inside_gauge": 11.0}, "inside_gauge")])
def test_bad_geometry_names_the_argument(kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        linear_chamber_response(**{"period": 7.0, **kwargs})


def test_the_resonance_report_reads_the_chambers_own_geometry_and_gauges() -> None:
    from workflows.studies import linear_reference, study_cases
    rows = linear_reference(study_cases("resonance", quick=True).cases)
    assert [r["T"] for r in rows] == [5.0, 7.0, 9.0]
    # DESIGN.md §6: h 10 m, draft 5 m, wall 1 m, chamber 10 m, eta_in at its centre, eta_out 1 m seaward
    direct = linear_chamber_response(7.0, depth=10.0, draft=5.0, wall_thickness=1.0, chamber_length=10.0,
                                     inside_gauge=5.0, outside_gauge=1.0)
    assert rows[1]["K"] == direct.K and rows[1]["phi_deg"] == direct.phi_deg


def test_phase_lags_are_drawn_without_their_360_degree_jumps() -> None:
    from workflows.report import _unwrapped
    np.testing.assert_allclose(_unwrapped("phi_deg", [-176.4, 124.4, 93.2]), [183.6, 124.4, 93.2])
    np.testing.assert_allclose(_unwrapped("phi_deg", [174.6, -170.0]), [174.6, 190.0])
    assert list(_unwrapped("K", [1.0, -2.0])) == [1.0, -2.0]


def test_a_pressure_on_the_chamber_radiates_the_power_it_puts_in() -> None:
    # the radiation problem's energy balance: the mean power of a uniform pressure p0 cos(wt) on the chamber's
    # surface, -<p dV/dt>, leaves as the wave radiated to sea, (1/2) rho g a_r^2 c_g (rho = 1)
    from workflows.analysis.dispersion import group_velocity
    from workflows.analysis.owc_matched_eigenfunctions import _Geometry, _solve
    geo = _Geometry(10.0, 5.0, 1.0, 10.0)
    for period in (5.0, 7.8, 12.0):
        omega = 2 * math.pi / period
        sol = _solve(omega, geo, 60, incident=False, pressure_head=1.0)
        power_in = -0.5 * (np.conj(1.0) * (-1j * omega * sol.chamber_volume())).real
        a_r = abs(1j * omega / G * sol.R[0] * sol.surface[0])
        assert power_in == pytest.approx(0.5 * G * a_r**2 * group_velocity(period, 10.0), rel=1e-6)


def test_a_slow_pressure_pushes_the_column_down_by_its_head_and_a_released_column_comes_to_rest() -> None:
    from workflows.analysis.owc_matched_eigenfunctions import chamber_pressure_response, linear_free_decay
    slow = chamber_pressure_response(0.005)
    assert slow.real == pytest.approx(1.0, abs=1e-3) and abs(slow.imag) < 0.01  # the radiated part ~ omega
    t = np.linspace(0.0, 60.0, 61)
    eta = linear_free_decay(t, omega_max=6.0, samples=600)
    assert eta[0] == pytest.approx(1.0)
    # released, it falls, and 40 s on it has settled (a ringing of about 1 % stays: the closed chamber's sloshing
    # modes, which the gap under the wall barely lets radiate)
    assert eta[1] < 1.0 and np.all(np.abs(eta[40:]) < 0.03)
