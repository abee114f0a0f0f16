"""hopper_sim.analysis.metrics on hand-built signals whose metrics are known by construction (the
definitions of the README's Metrics paragraph), plus limiter_hit from plant runs that touch each
limiter: every limiter is reported on its own, the 10 ms transient window, landings, apexes, RMS."""

from __future__ import annotations

import numpy as np
import pytest

from hopper_sim.analysis.metrics import Landing, Metrics, controlled_window, format_table, run_metrics
from hopper_sim.physics.params import RobotParams
from hopper_sim.physics.plant import HopperPlant, InitialState

R = RobotParams()
LIMITS = (R.z_bls, R.z_bus, R.z_tus)
DT = 1e-3


def _run(n: int = 200, **over: np.ndarray) -> dict[str, np.ndarray]:
    """A quiet run: toe in the air at 0.1 m, body at 0.6 m at rest, no force, alpha 1."""
    sig = {
        "t": np.arange(n) * DT,
        "z_b": np.full(n, 0.6),
        "v_b": np.zeros(n),
        "z_t": np.full(n, 0.1),
        "f_contact": np.zeros(n),
        "z_ref": np.full(n, 0.1),
        "alpha": np.ones(n),
    }
    sig.update(over)
    return sig


def _metrics(sig: dict[str, np.ndarray], scenario: str = "hop") -> Metrics:
    return run_metrics(sig, scenario, LIMITS)


@pytest.mark.parametrize(
    ("signal", "index", "value", "hit"),
    [
        ("z_b", 50, R.z_bls, True),  # at Z_bls: the lower stop acts (it acts while z <= p)
        ("z_b", 50, R.z_bls - 0.01, True),
        ("z_b", 50, R.z_bls + 1e-6, False),
        ("z_b", 120, R.z_bus, True),
        ("z_b", 120, R.z_bus + 0.01, True),
        ("z_b", 120, R.z_bus - 1e-6, False),
        ("z_t", 199, R.z_tus, True),
        ("z_t", 0, R.z_tus + 0.01, True),
        ("z_t", 199, R.z_tus - 1e-6, False),
    ],
)
def test_limiter_hit_reports_each_limiter_on_its_own(signal, index, value, hit):
    """One sample at, beyond or just short of one limiter height, everything else clear: limiter_hit
    is set by that limiter alone (Z_bls and Z_bus on the body, Z_tus on the toe)."""
    sig = _run()
    sig[signal] = sig[signal].copy()
    sig[signal][index] = value
    assert _metrics(sig).limiter_hit is hit


def _plant_heights(z_t: float, v_t: float, z_b: float, v_b: float, n: int = 60) -> dict[str, np.ndarray]:
    """Samples of a passive plant run (motor off) as the metrics read them."""
    plant = HopperPlant(R, 9.81, DT, 4, InitialState(z_t, v_t, z_b, v_b))
    rows = []
    for _ in range(n):
        s = plant.sample()
        rows.append((s.t, s.z_b, s.v_b, s.z_t, s.f_contact))
        plant.step(0.0)
    t, zb, vb, zt, f = (np.array(c) for c in zip(*rows, strict=True))
    return _run(n, t=t, z_b=zb, v_b=vb, z_t=zt, f_contact=f, z_ref=zt)


@pytest.mark.parametrize(
    ("init", "hit"),
    [
        ((0.6, 0.0, R.z_bls + 0.005, -1.0), True),  # body falls onto Z_bls
        ((0.6, 0.0, R.z_bus - 0.005, 1.0), True),  # body rises into Z_bus
        ((R.z_tus - 0.005, 1.0, 1.0, 0.0), True),  # toe rises into Z_tus
        ((0.6, 0.0, 1.0, 0.0), False),  # both in the air, clear of every limiter
        ((0.005, -1.0, 1.0, 0.0), False),  # the toe lands on the ground: not a limiter
    ],
)
def test_limiter_hit_of_plant_runs(init, hit):
    """The plant touching each limiter (its own spring-damper stops it there) is reported by the
    metric, which sees only sampled heights; a ground contact is not a limiter hit."""
    sig = _plant_heights(*init)
    assert _metrics(sig).limiter_hit is hit


@pytest.mark.parametrize(("dt", "skip"), [(1e-3, 10), (5e-4, 20), (2e-3, 5), (2.5e-4, 40)])
def test_controlled_window_starts_10_ms_after_touchdown(dt, skip):
    """The controlled part starts CONTROL_DELAY_S = 10 ms after touchdown whatever the sampling rate,
    and ends at the first sample with v_b >= 0 (v_b = 0 is stopped), or at the contact's end."""
    v_b = -np.ones(400)
    v_b[skip + 30 :] = 0.0
    assert controlled_window(v_b, 7, 400, dt) == (7 + skip, skip + 30)
    assert controlled_window(v_b, 7, skip + 20, dt) == (7 + skip, skip + 20)  # lift-off first
    v_b[skip + 12] = 1e-9
    assert controlled_window(v_b, 7, 400, dt) == (7 + skip, skip + 12)


def _landing_run() -> dict[str, np.ndarray]:
    """Flight for 50 ms, contact 50-149 ms, flight after. Ground force: a 100 N transient at 52 ms
    (inside the first 10 ms), 60 N then a 65 N sample at 70 ms while the body falls, body stopped
    (v_b = 0) from 90 ms, 120 N at 100 ms after it stopped."""
    n = 200
    z_t = np.full(n, 0.05)
    z_t[50:150] = 0.0
    f = np.zeros(n)
    f[50:150] = 60.0
    f[52], f[70], f[100] = 100.0, 65.0, 120.0
    v_b = np.zeros(n)
    v_b[:90] = -1.0
    return _run(n, z_t=z_t, f_contact=f, v_b=v_b, z_ref=np.where(z_t > 0, 0.05, 0.0))


def test_landing_metrics_of_a_hand_built_landing():
    """peak = largest force of the contact (120 N, after the stop), controlled max = largest force in
    [touchdown + 10 ms, body stopped) = 65 N (the 100 N transient and the 120 N are outside it)."""
    m = _metrics(_landing_run(), "drop")
    assert m.landings == [Landing(0.050, 0.150, 120.0, 65.0, 0.090)]
    assert m.extra == {"landing_force_max_N": 65.0, "body_stopped_s": 0.090}


def test_landing_without_stop_or_lift_off_and_short_contacts():
    """A body still falling at the end: no body_stopped; contact to the end: no lift-off; a contact
    shorter than 10 ms has no controlled part; drop extras are None without a landing."""
    sig = _landing_run()
    sig["v_b"] = -np.ones(200)
    sig["z_t"] = np.where(np.arange(200) >= 50, 0.0, 0.05)
    (lg,) = _metrics(sig).landings
    assert (lg.liftoff_s, lg.body_stopped_s) == (None, None)
    assert lg.controlled_max_n == lg.peak_n == 120.0  # body never stops: the window runs to the end
    short = _run(z_t=np.where((np.arange(200) >= 50) & (np.arange(200) < 55), 0.0, 0.05))
    (lg,) = _metrics(short).landings
    assert lg.controlled_max_n is None and lg.body_stopped_s is None and lg.liftoff_s == pytest.approx(0.055)
    assert _metrics(_run(), "drop").extra == {"landing_force_max_N": None, "body_stopped_s": None}
    assert _metrics(_landing_run(), "hop").extra == {}


@pytest.mark.parametrize(("gap", "count"), [(19, 1), (20, 2), (5, 1), (40, 2)])
def test_contacts_closer_than_20_ms_are_one_landing(gap, count):
    """MIN_FLIGHT_S = 20 ms: a flight of 19 samples at 1 kHz joins two contacts, one of 20 does not."""
    z_t = np.full(300, 0.05)
    z_t[50:100] = 0.0
    z_t[100 + gap : 150 + gap] = 0.0
    landings = _metrics(_run(300, z_t=z_t)).landings
    assert len(landings) == count
    assert landings[0].touchdown_s == pytest.approx(0.050)  # a merged landing starts at its first contact
    assert landings[-1].liftoff_s == pytest.approx(0.150 + gap * DT)


def test_coarse_sampling_never_merges_contacts_a_sample_apart():
    """At 20 Hz (dt = 50 ms > MIN_FLIGHT_S) one flight sample is 50 ms of flight: two landings."""
    t = np.arange(12) * 0.05
    z_t = np.array([0.1, 0.0, 0.0, 0.1, 0.0, 0.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1])
    m = _metrics(_run(12, t=t, z_t=z_t))
    assert [lg.touchdown_s for lg in m.landings] == pytest.approx([0.05, 0.2])


def test_runs_of_one_and_two_samples():
    """One sample: no time step (dt taken as 1 s), a landing of one sample; two samples on the ground
    at 1 kHz: 2 ms of contact, shorter than the 10 ms transient, so no controlled part."""
    one = _metrics(_run(1, z_t=np.zeros(1), f_contact=np.full(1, 7.0)))
    assert [(lg.touchdown_s, lg.peak_n, lg.liftoff_s) for lg in one.landings] == [(0.0, 7.0, None)]
    two = _metrics(_run(2, z_t=np.zeros(2), f_contact=np.full(2, 7.0), v_b=-np.ones(2)))
    assert two.landings[0].controlled_max_n is None and two.landings[0].body_stopped_s is None


def test_body_already_stopped_when_the_window_opens():
    """v_b >= 0 from before touchdown + 10 ms: the controlled part is the single sample at touchdown
    + 10 ms (its force), and body_stopped is that sample's time."""
    sig = _landing_run()
    sig["v_b"] = np.zeros(200)
    sig["f_contact"][60], sig["f_contact"][61] = 61.0, 90.0
    (lg,) = _metrics(sig).landings
    assert (lg.controlled_max_n, lg.body_stopped_s) == (61.0, pytest.approx(0.060))


def test_contact_of_exactly_the_transient_length_has_no_controlled_part():
    """A 10 ms contact ends where its controlled part would begin: controlled max None, not the force
    of the next (flight) sample."""
    z_t = np.full(200, 0.05)
    z_t[50:60] = 0.0
    (lg,) = _metrics(_run(z_t=z_t, v_b=-np.ones(200))).landings
    assert lg.controlled_max_n is None and lg.liftoff_s == pytest.approx(0.060)


def test_flights_a_single_contact_sample_apart_are_two_flights():
    """Two complete flights separated by one ground sample each have their apex."""
    z_t = np.zeros(120)
    z_t[10:40] = np.linspace(0.01, 0.3, 30)
    z_t[41:80] = np.linspace(0.2, 0.01, 39)
    m = _metrics(_run(120, z_t=z_t))
    assert m.hop_apex_m == pytest.approx([0.3, 0.2])


def test_contact_tolerance_is_one_nanometre():
    """z_t <= 1e-9 m counts as on the ground (the hop's first sample, 5e-17 m), 1.1e-9 m does not."""
    for z, count in ((1e-9, 1), (5e-17, 1), (1.1e-9, 0), (-1e-3, 1)):
        z_t = np.full(200, 0.05)
        z_t[60:120] = z
        assert len(_metrics(_run(z_t=z_t)).landings) == count, z


def test_apex_of_complete_flights_only_and_tracking_errors():
    """hop apex: highest toe sample of each flight that starts and ends inside the run (not the first
    nor the last); toe RMS over the run and over y > 0, alpha min; all by hand."""
    n = 100
    z_t = np.zeros(n)
    z_t[:10] = 0.3  # flight from the start: incomplete
    z_t[30:60] = np.linspace(0.01, 0.2, 30)  # complete flight, apex 0.2
    z_t[90:] = 0.5  # flight to the end: incomplete
    z_b = z_t + 0.5
    z_ref = np.zeros(n)
    z_ref[30:60] = z_t[30:60] + 0.01  # tracking error 1 cm in this flight, 0 elsewhere...
    z_ref[:10], z_ref[90:] = 0.3, 0.5
    z_t_err = z_t.copy()
    z_t_err[5] = 0.3 - 0.02  # ...and 2 cm at one sample of the first flight
    alpha = np.ones(n)
    alpha[40] = 0.25
    m = _metrics(_run(n, z_t=z_t_err, z_b=z_b, z_ref=z_ref, alpha=alpha))
    assert m.hop_apex_m == [pytest.approx(0.2)] and m.body_apex_m == [pytest.approx(0.7)]
    flying = 10 + 30 + 10
    assert m.toe_rms_m == pytest.approx(np.sqrt((30 * 0.01**2 + 0.02**2) / n))
    assert m.toe_rms_flight_m == pytest.approx(np.sqrt((30 * 0.01**2 + 0.02**2) / flying))
    assert m.alpha_min == 0.25
    assert _metrics(_run(z_ref=np.zeros(200))).toe_rms_flight_m == 0.0  # no flight reference


def test_json_document_has_the_documented_keys():
    """--metrics-json: the README's keys with the per-landing values, the extras and the params."""
    m = _metrics(_landing_run(), "drop")
    doc = m.to_json({"alpha.f_lim": 60.0})
    assert set(doc) == {
        "landing_peaks_N", "landing_controlled_max_N", "touchdowns_s", "alpha_min", "toe_rms_m",
        "toe_rms_flight_m", "hop_apex_m", "body_apex_m", "limiter_hit", "landings",
        "landing_force_max_N", "body_stopped_s", "params",
    }
    assert doc["landing_peaks_N"] == [120.0] and doc["landing_controlled_max_N"] == [65.0]
    assert doc["touchdowns_s"] == [0.05] and doc["alpha_min"] == 1.0 and doc["limiter_hit"] is False
    assert doc["toe_rms_m"] == m.toe_rms_m and doc["toe_rms_flight_m"] == m.toe_rms_flight_m
    assert doc["hop_apex_m"] == [] and doc["body_apex_m"] == []
    assert doc["landings"] == [
        {"touchdown_s": 0.05, "liftoff_s": 0.15, "peak_n": 120.0, "controlled_max_n": 65.0, "body_stopped_s": 0.09}
    ]
    assert doc["landing_force_max_N"] == 65.0 and doc["body_stopped_s"] == 0.09
    assert doc["params"] == {"alpha.f_lim": 60.0}


def test_table_prints_every_field():
    """The printed table, written out by hand for a two-landing run with a limiter hit and extras."""
    m = Metrics(
        landings=[Landing(0.0, 0.25, 101.25, 60.04, 0.0781), Landing(1.0, None, 99.0, None, None)],
        alpha_min=0.12345,
        toe_rms_m=0.0199,
        toe_rms_flight_m=0.0099,
        hop_apex_m=[0.4, 0.3995],
        body_apex_m=[0.9, 0.9],
        limiter_hit=True,
        extra={"landing_force_max_N": 60.04, "target_met": False, "floor": None, "n": 3},
    )
    expected = "\n".join(
        [
            "title line",
            "landing touchdown s   peak N controlled max N body stopped s",
            "      1       0.000    101.2             60.0          0.078",
            "      2       1.000     99.0                -              -",
            "alpha min          0.1235",
            "toe RMS error      19.90 mm (in flight 9.90 mm)",
            "hop apex (toe)     0.400, 0.400 m",
            "limiter hit        yes",
            "landing_force_max_N 60.040",
            "target_met          no",
            "floor               -",
            "n                   3",
        ]
    )
    assert format_table(m, "title line") == expected
    m.limiter_hit, m.hop_apex_m, m.extra = False, [], {"ok": True}
    lines = format_table(m).splitlines()
    assert lines[0].startswith("landing") and "hop apex (toe)     - m" in lines
    assert "limiter hit        no" in lines and lines[-1] == "ok                  yes"
