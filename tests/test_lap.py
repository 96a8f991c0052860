"""A flying lap: the speed table from the car's quasi-steady profile, the target and the
pedal's feedforward along it, the lap timed line to line, bad inputs."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from helpers import car_constants, inputs

from lsd_core.differential import LEFT_FASTER
from lsd_core.driver import pedal_feedforward
from lsd_core.manoeuvre import ManoeuvreModel
from lsd_core.manoeuvres.lap import car_envelope, crossing_times_s
from lsd_core.params import ParameterError
from lsd_core.simulate import _off_track, _table_target
from lsd_core.speed_profile import envelope, lap_time_s, speed_profile
from lsd_core.track import TRACK_COLUMNS, edge_room, read_samples
from lsd_core.units import GRAVITY_MPS2
from lsd_core.vehicle import (
    A_TBIAS,
    A_TROAD,
    DRIVELINE_LOSS,
    ENGINE_WORK,
    N_AUX,
    N_STATE,
    W_FL,
    W_FR,
    Commands,
    aero_drag_n,
    case_torque_nm,
    derivatives,
    engine_torque_nm,
    rolling_resistance_force_n,
    steady_straight_state,
)
from pipeline.build import compose_config
from pipeline.job.identity import physics_config, run_id
from pipeline.job.run import stored_run
from pipeline.verify import verify_run

LAP = ("manoeuvre=lap",)


@pytest.fixture(scope="module")
def lap():
    return inputs(*LAP).simulate()


def test_the_speed_table_is_the_cars_quasi_steady_profile():
    """Along the unrolled path the table gives each arc its point of the circuit's profile:
    at the line the lap's first point, on the run-in the lap's last ones; the start is the
    table's first speed."""
    run = inputs(*LAP)
    car, lap_ = car_constants(run), run.manoeuvre
    man = lap_.model_for(car, run.tyre)
    circuit = lap_.circuit
    top = car.engine_speed_radps[-1] / car.overall_ratios[-1] * car.wheel_radius_m
    limits = envelope(car, run.tyre, top, 1.0)
    assert car_envelope(car, run.tyre) is car_envelope(car, run.tyre)  # computed once
    for got, want in zip(car_envelope(car, run.tyre), limits, strict=True):
        np.testing.assert_array_equal(got, want)  # the cached one is the car's own
    profile = speed_profile(limits, circuit.curvature_1pm, circuit.length_m)
    path = lap_.path()
    line = int(np.searchsorted(path.s0_m, lap_.line_m))
    assert man.speed_table_s_m[line] == lap_.line_m
    assert man.speed_table_mps[line] == profile[0]
    n = circuit.length_m.size
    np.testing.assert_array_equal(man.speed_table_mps[line:line + n], profile)
    np.testing.assert_array_equal(man.speed_table_mps[:line], profile[n - line:])
    assert man.start_speed_mps == man.speed_table_mps[0]
    assert man.brakes and math.isnan(lap_.model().start_speed_mps)


def test_the_target_and_its_rate_along_a_table():
    """Linear in speed between the table's points; the rate v dv/ds of the interval, 0 past
    the table's ends."""
    man = ManoeuvreModel(10.0, 0.0, 0.0, math.inf, math.inf, math.inf, True, 60.0, math.inf,
                         math.inf, speed_table_s_m=np.array([0.0, 100.0, 200.0]),
                         speed_table_mps=np.array([10.0, 20.0, 20.0]))
    assert _table_target(man, 50.0) == pytest.approx((15.0, (400.0 - 100.0) / 200.0))
    assert _table_target(man, 150.0) == (20.0, 0.0)
    assert _table_target(man, 250.0) == (20.0, 0.0)


def test_the_pedal_feedforward_balances_the_longitudinal_forces():
    """Between its limits the throttle's share of the engine's force range gives m a plus the
    drag and rolling resistance; a deceleration beyond the engine's coast force is the brake
    pedal's share of the brakes' force; beyond either the pedal stays full; in neutral 0."""
    run = inputs(*LAP)
    car = car_constants(run)
    speed, ratio = 30.0, car.overall_ratios[3]
    resist = aero_drag_n(car, speed) + rolling_resistance_force_n(car,
                                                                  car.mass_kg * GRAVITY_MPS2)
    low, full = (pedal_feedforward(car, speed, ratio, a) for a in (-1e3, 1e3))
    assert (low, full) == (-1.0, 1.0)
    pedals = [pedal_feedforward(car, speed, ratio, a) for a in np.linspace(-15.0, 3.0, 50)]
    assert np.all(np.diff(pedals) > 0.0)
    # the pedal of a hold at this speed: the share of the engine's force range that gives
    # the drag and rolling resistance
    engine = ratio * speed / car.wheel_radius_m
    full_n, coast_n = (case_torque_nm(car, ratio, engine_torque_nm(car, engine, p))
                       / car.wheel_radius_m for p in (1.0, 0.0))
    assert pedal_feedforward(car, speed, ratio, 0.0) == pytest.approx(
        (resist - coast_n) / (full_n - coast_n), rel=1e-12)
    # a deceleration the brakes give: the brake force is the pedal's share of theirs
    # (the brakes slow the wheels and the engine too: the mass factor m + (4 J_w + J_e i^2)/R^2)
    brakes_n = 2.0 * (car.brake_torque_front_nm + car.brake_torque_rear_nm) / car.wheel_radius_m
    p_a = pedal_feedforward(car, speed, ratio, -10.0)
    p_b = pedal_feedforward(car, speed, ratio, -12.0)
    rotating_kg = (4.0 * car.wheel_inertia_kgm2 + car.engine_inertia_kgm2 * ratio**2
                   ) / car.wheel_radius_m**2
    assert 0.03 < rotating_kg / car.mass_kg < 0.15  # a racing car's few per cent in 4th
    assert (p_a - p_b) * brakes_n == pytest.approx(2.0 * (car.mass_kg + rotating_kg), rel=1e-9)
    assert pedal_feedforward(car, speed, 0.0, -10.0) == 0.0


def test_crossing_times_of_a_steady_run():
    time = np.linspace(0.0, 10.0, 101)
    distance = 20.0 * time
    np.testing.assert_allclose(crossing_times_s(distance, time, np.array([15.0, 101.0])),
                               [0.75, 5.05], rtol=1e-12)


def test_the_lap_is_timed_line_to_line(lap):
    """The lap finishes; its sectors add up to the lap time, which is the crossing of the
    line the second time less the first."""
    summary, channels = lap.summary, lap.channels
    assert summary.status == "ok"
    sectors = [getattr(summary, f"sector_{k}_time_s") for k in (1, 2, 3)]
    assert sum(sectors) == pytest.approx(summary.lap_time_s, rel=1e-12)
    assert all(s > 0.0 for s in sectors)
    lap_ = inputs(*LAP).manoeuvre
    marks = lap_.line_m + np.array([0.0, lap_.circuit.lap_length_m])
    first, second = crossing_times_s(channels["distance_m"], channels["time_s"], marks)
    assert summary.lap_time_s == pytest.approx(second - first, rel=1e-12)
    assert summary.lap_min_speed_mps < summary.lap_max_speed_mps
    assert summary.lap_brake_work_j > 0.0 and summary.lap_tyre_work_j > 0.0
    quasi = inputs(*LAP)
    car = car_constants(quasi)
    top = car.engine_speed_radps[-1] / car.overall_ratios[-1] * car.wheel_radius_m
    circuit = lap_.circuit
    qss = lap_time_s(speed_profile(envelope(car, quasi.tyre, top, 1.0),
                                   circuit.curvature_1pm, circuit.length_m), circuit.length_m)
    # the transient car is no quicker than its envelope, and within 3 % of it
    assert qss < summary.lap_time_s < 1.03 * qss


def test_the_lap_balances_its_energy(lap):
    """Line to line, the engine's work at the crank less what the driveline's efficiency and
    the differential's friction take, the work against drag and rolling resistance, the tyres'
    frictional work and the brakes' is the change of the kinetic energy (body, wheels, the
    engine in gear) and of the engine's at each shift (the gearbox in neutral carries none,
    and engages the new gear at its speed at once): within 1 % of the engine's work."""
    run = inputs(*LAP)
    car, channels, lap_ = car_constants(run), lap.channels, run.manoeuvre
    time = channels["time_s"]
    ends = crossing_times_s(channels["distance_m"], time,
                            lap_.line_m + np.array([0.0, lap_.circuit.lap_length_m]))

    def over_lap(name: str) -> float:
        start, end = np.interp(ends, time, channels[name])
        return float(end - start)

    def engine_energy_j(row: int) -> float:
        """The engine's kinetic energy at a logged row, in the gear it logs."""
        ratio = car.overall_ratios[channels["gear"][row] - 1]
        case = 0.5 * (channels["wheel_speed_fl_radps"][row] + channels["wheel_speed_fr_radps"][row])
        return 0.5 * car.engine_inertia_kgm2 * (ratio * case) ** 2

    def kinetic_j(at_s: float) -> float:
        k = int(np.searchsorted(time, at_s))
        wheels = sum(np.interp(at_s, time, channels[f"wheel_speed_{w}_radps"]) ** 2
                     for w in ("fl", "fr", "rl", "rr"))
        return (0.5 * car.mass_kg * np.interp(at_s, time, channels["speed_mps"]) ** 2
                + 0.5 * car.yaw_inertia_kgm2 * np.interp(at_s, time,
                                                         channels["yaw_rate_radps"]) ** 2
                + 0.5 * car.wheel_inertia_kgm2 * wheels + engine_energy_j(k))

    shifts = [t for t, name, _ in lap.events if name == "gear" and ends[0] < t < ends[1]]
    assert len(shifts) >= 6  # up and down through the gears
    engaged = [int(np.searchsorted(time, t + car.shift_time_s)) + 1 for t in shifts]
    steps = sum(engine_energy_j(after) - engine_energy_j(int(np.searchsorted(time, t)) - 1)
                for t, after in zip(shifts, engaged, strict=True))
    engine = over_lap("engine_work_j")
    spent = sum(over_lap(name) for name in (
        "driveline_loss_j", "drag_work_j", "rolling_work_j", "brake_work_j",
        *(f"tyre_work_{w}_j" for w in ("fl", "fr", "rl", "rr"))))
    assert over_lap("driveline_loss_j") > 0.02 * engine  # the 0.95 gearbox and more
    assert engine - spent - (kinetic_j(ends[1]) - kinetic_j(ends[0]) - steps) == pytest.approx(
        0.0, abs=0.01 * engine)


def test_the_driveline_loss_is_what_the_wheels_do_not_get():
    """At a slipping plate differential on full throttle, the crank's power less the loss is
    what the two driven wheels take from the differential (each side's torque from its
    wheel's equation, J_w dw/dt - T_road) and the engine's inertia; the differential's
    friction, T_b (w_left - w_right) / 2, is part of the loss."""
    run = inputs("diff=plate")
    car, tyre, diff = car_constants(run), run.tyre.coefficients, run.diff.model()
    ratio = car.overall_ratios[2]
    state, _ = steady_straight_state(car, run.tyre, 25.0, ratio)
    state[W_FL] += 5.0  # the left wheel spinning ahead
    dstate, aux = np.zeros(N_STATE), np.zeros(N_AUX)
    derivatives(car, tyre, diff, state, Commands(0.0, 1.0, 0.0, ratio, math.nan), LEFT_FASTER,
                dstate, aux)
    case = 0.5 * (state[W_FL] + state[W_FR])
    crank = engine_torque_nm(car, ratio * case, 1.0) * ratio * case
    wheels = sum((car.wheel_inertia_kgm2 * dstate[W_FL + i] - aux[A_TROAD + i])
                 * state[W_FL + i] for i in (0, 1))
    engine = car.engine_inertia_kgm2 * ratio**2 * 0.5 * (dstate[W_FL] + dstate[W_FR]) * case
    assert dstate[ENGINE_WORK] == pytest.approx(crank, rel=1e-12)
    assert dstate[DRIVELINE_LOSS] == pytest.approx(crank - wheels - engine, rel=1e-9)
    friction = 0.5 * aux[A_TBIAS] * (state[W_FL] - state[W_FR])
    assert 0.0 < friction < dstate[DRIVELINE_LOSS]  # the gearbox takes the rest


def test_halving_the_step_moves_the_lap_time_by_under_5_ms(lap):
    """With the driver running every step, halving the step moves the lap time by less than
    5 ms; with it sampled every 2.5 ms still, the car alone refined, by less than a tenth of
    the numerics' budget (1 ms; pipeline.accuracy): the driver reads the state of its
    sample, so what is left is the car's own fourth-order error."""
    halved = inputs(*LAP, "solver.dt_s=0.00125").simulate().summary
    pinned = inputs(*LAP, "solver.dt_s=0.00125", "driver.sample_time_s=0.0025"
                    ).simulate().summary
    assert halved.status == pinned.status == "ok"
    assert abs(halved.lap_time_s - lap.summary.lap_time_s) < 0.005
    assert abs(pinned.lap_time_s - lap.summary.lap_time_s) < 0.0001


def test_an_axle_beyond_an_edge_is_off_the_track():
    """The rule on a straight with 1 m of room each side and a 1.6 m track: the CG up to
    1.8 m to a side keeps an axle's inner wheel on the track; yawed to the path, the front
    axle swings out first."""
    car = car_constants(inputs(*LAP))._replace(track_front_m=1.6, track_rear_m=1.6)
    edges = ManoeuvreModel(10.0, 0.0, 0.0, math.inf, math.inf, math.inf, True, 60.0, math.inf,
                           math.inf, edge_table_s_m=np.array([0.0, 100.0]),
                           left_room_m=np.ones(2), right_room_m=np.ones(2))
    for lateral, off in ((1.79, False), (1.81, True), (-1.79, False), (-1.81, True)):
        assert _off_track(edges, car, 50.0, lateral, 0.0) is off
    a, b = car.cg_to_front_m, car.cg_to_rear_m
    assert not _off_track(edges, car, 50.0, 1.70, math.asin(0.05 / a))  # front at 1.75 m
    yaw = math.asin(0.15 / a)  # the front axle 15 cm further out than the CG, the rear in
    assert _off_track(edges, car, 50.0, 1.70, yaw)
    assert _off_track(edges, car, 50.0, 1.70, -yaw) is (1.70 + 0.15 * b / a > 1.8)


def test_a_car_that_leaves_the_track_fails_naming_where():
    """A driver with a tenth of the steering's path gain runs wide; the run ends where an
    axle's centre, placed from the logged pose, is first more than half its track beyond an
    edge of the track file's centre line and widths, and the reason names the distance."""
    run = inputs(*LAP, "driver.path_error_gain_radpm=0.015",
                 "driver.path_error_integral_gain_radpms=0", "manoeuvre.max_path_error_m=50")
    result = run.simulate()
    summary, channels, lap_ = result.summary, result.channels, run.manoeuvre
    assert summary.status == "failed"
    reason = re.fullmatch(r"left the track \(an axle's two wheels beyond an edge\) at "
                          r"([\d,]+) m round the lap", summary.end_reason)
    assert reason
    car = car_constants(run)
    track = read_samples(lap_.track_csv, TRACK_COLUMNS).values
    heading = channels["heading_rad"]
    beyond = np.full(heading.size, -np.inf)
    for arm, track_m in ((car.cg_to_front_m, car.track_front_m),
                         (-car.cg_to_rear_m, car.track_rear_m)):
        axle = np.c_[channels["x_m"] + arm * np.cos(heading),
                     channels["y_m"] + arm * np.sin(heading)]
        room = np.minimum(*edge_room(axle, track))
        beyond = np.maximum(beyond, -room - 0.5 * track_m)
    # the run's check is in the race line's frame with the edges' room linear between the
    # line's samples 5 m apart: within about 0.1 m of the track file's own geometry (0.02-0.07
    # m at the crossing in runs of path gains 0.010-0.015)
    assert np.all(beyond[:-5] < 0.1)  # on the track until the end ...
    assert beyond[-1] > -0.1  # ... where an axle is off it
    where = (channels["distance_m"][-1] - lap_.line_m) % lap_.circuit.lap_length_m
    assert float(reason.group(1).replace(",", "")) == pytest.approx(where, abs=3.0)


@pytest.mark.parametrize(("override", "start"), [
    ("manoeuvre.sector_ends=[0.6,0.3]", "manoeuvre.sector_ends=[0.6, 0.3]: must be two"),
    ("manoeuvre.track_csv=nowhere.csv", "manoeuvre.track_csv='nowhere.csv': no such file"),
    ("manoeuvre.run_in_m=4000", "manoeuvre.run_in_m=4000.0: run-in 4000 m"),
])
def test_bad_lap_inputs_are_one_line_naming_the_key(override, start):
    with pytest.raises(ParameterError) as err:
        inputs(*LAP, override).simulate()
    assert str(err.value).startswith(start) and "\n" not in str(err.value)


def test_the_track_group_picks_the_circuit_and_the_run_id():
    """``track=oschersleben`` gives the other circuit's files (a lap's own keys), so its runs
    have their own ids."""
    brands, oschersleben = (compose_config(*LAP, f"track={t}")
                            for t in ("brands_hatch", "oschersleben"))
    assert compose_config(*LAP).manoeuvre == brands.manoeuvre  # the default circuit
    lengths = {inputs(*LAP, f"track={t}").manoeuvre.circuit.lap_length_m
               for t in ("brands_hatch", "oschersleben")}
    assert len(lengths) == 2
    assert "Oschersleben" in physics_config(oschersleben)["manoeuvre"]["track_csv"]
    assert run_id(physics_config(brands)) != run_id(physics_config(oschersleben))


def test_the_run_id_hashes_the_circuit_files(tmp_path):
    """A user's circuit: the same config over an edited race line file is another run, and
    verify says the stored run's file has changed."""
    tum = inputs(*LAP).manoeuvre
    track, line = tmp_path / "track.csv", tmp_path / "line.csv"
    track.write_bytes(Path(tum.track_csv).read_bytes())
    line.write_bytes(Path(tum.race_line_csv).read_bytes())
    files = (f"manoeuvre.track_csv={track}", f"manoeuvre.race_line_csv={line}")
    physics = physics_config(compose_config(*LAP, *files, "manoeuvre.time_limit_s=2"))
    before = run_id(physics_config(compose_config(*LAP, *files)))
    assert run_id(physics_config(compose_config(*LAP, *files))) == before
    stored_id, _, _ = stored_run(physics, tmp_path / "store")  # a short run: stored, failed
    assert verify_run(tmp_path / "store" / stored_id, 0.0)[0]
    rows = line.read_text().splitlines()
    k = next(i for i, row in enumerate(rows) if row and not row.startswith("#"))
    x, y = (float(v) for v in rows[k].split(","))
    rows[k] = f"{x + 0.01},{y}"  # a centimetre
    line.write_text("\n".join(rows) + "\n")
    assert run_id(physics_config(compose_config(*LAP, *files))) != before
    ok, _, _, note = verify_run(tmp_path / "store" / stored_id, 0.0)
    assert not ok and note == f"manoeuvre file {line} has changed"
