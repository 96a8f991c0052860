"""The tests beyond the paper: the torque-sensing and the controlled differential, split
friction, lift-off in a turn (ISO 9816) and the steady-state circle (ISO 4138)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from helpers import car_constants, inputs
from omegaconf import OmegaConf

from lsd_core.differential import clutch_actuator_torque_nm, clutch_torque_command_nm
from lsd_core.differentials.torsen import TorsenParams
from lsd_core.manoeuvres.liftoff import ENGINE_SPEED_FRACTION_OF_MAX_POWER, power_off_reaction
from lsd_core.params import ParameterError
from lsd_core.simulate import SUMMARY_NUMBERS, summary_numbers
from lsd_core.tyre import mf_forces, mounted_tyre_forces, road_tyre_forces
from lsd_core.units import GRAVITY_MPS2
from lsd_core.vehicle import max_power_engine_speed_radps
from pipeline.launch.sweeper import parse_override

ROOT = Path(__file__).resolve().parent.parent

TBR_DRIVE = 2.1  # conf/diff/torsen.yaml
#: the plate differential as the controlled one's map, with no extra terms and no lag
IMITATES_PLATE = ("diff.speed_difference_gain_nmsprad=0", "diff.lateral_gain_nmpmps2=0",
                  "diff.actuator_time_constant_s=0")


def test_torsen_wheel_torques_stand_at_its_bias_ratio():
    """Chocholek (1988): T_high / T_low = TBR at the locking torque, in drive and coast."""
    params = TorsenParams(TBR_DRIVE, 1.9, 0.0)
    for t_d, tbr in ((800.0, 2.1), (-300.0, 1.9)):
        t_lock = float(params.locking_torque_nm(t_d, 5.0))
        assert (abs(t_d) + t_lock) / (abs(t_d) - t_lock) == pytest.approx(tbr, rel=1e-12)
    # it senses torque only: no speed dependence, and a preload adds on
    assert params.locking_torque_nm(800.0, 50.0) == params.locking_torque_nm(800.0, 0.0)
    assert TorsenParams(TBR_DRIVE, 1.9, 40.0).locking_torque_nm(0.0, 1.0) == 40.0
    with pytest.raises(ParameterError, match=r"torque_bias_ratio_drive=0\.5"):
        TorsenParams(0.5, 1.9, 0.0)


@pytest.fixture(scope="module")
def split_mu():
    return {d: inputs(f"diff={d}", "manoeuvre=split_mu").simulate()
            for d in ("open", "locked", "plate", "torsen")}


def test_split_friction_traction_order(split_mu):
    """On split friction the spool gets the most drive to the road and open the least, the
    plate and the torque-sensing differentials in between."""
    times = {d: run.summary.manoeuvre_time_s for d, run in split_mu.items()}
    assert all(run.summary.status == "ok" for run in split_mu.values())
    assert times["locked"] < min(times["plate"], times["torsen"])
    assert max(times["plate"], times["torsen"]) < times["open"]
    # the locked axle's unequal drive forces yaw the car: the driver corrects more than open
    assert split_mu["locked"].summary.max_steer_correction_rad > \
        2.0 * split_mu["open"].summary.max_steer_correction_rad


def test_split_friction_converges_with_the_step():
    """The slip saturation on the low-friction wheel is a sampled loop: with its gains scaled
    to the road (lsd_core.simulate._driver_step) it does not limit-cycle, so halving the step
    changes the time by under 2 ms (unscaled it moved 0.36 s)."""
    times = [inputs("diff=open", "manoeuvre=split_mu", f"solver.dt_s={dt}",
                    "solver.log_interval_s=0.005").simulate().summary.manoeuvre_time_s
             for dt in (0.0025, 0.00125)]
    assert times[0] == pytest.approx(times[1], abs=0.002)


def test_torsen_bias_stays_within_its_ratio_on_split_friction(split_mu):
    ch = split_mu["torsen"].channels
    t_d, t_b = ch["diff_input_torque_nm"], np.abs(ch["diff_bias_torque_nm"])
    drive = t_d > 50.0
    assert drive.sum() > 100 and (t_b[drive] > 0.2 * t_d[drive]).any()  # it does bias
    ratio = (t_d[drive] + t_b[drive]) / (t_d[drive] - t_b[drive])
    assert ratio.max() <= TBR_DRIVE * (1.0 + 1e-9)


def test_torsen_passes_next_to_nothing_with_a_wheel_without_grip():
    """Its weakness: with one driven wheel on a surface of almost no friction (no reaction
    torque), T_high <= TBR T_low ~ 0, so it drives the car little more than an open
    differential, while a spool or a preloaded plate drives it away."""
    def drive_force_n(diff):
        ch = inputs(f"diff={diff}", "manoeuvre=split_mu", "manoeuvre.low_friction_scale=0.02",
                    "manoeuvre.time_limit_s=3").simulate().channels
        return (ch["fx_fl_n"] + ch["fx_fr_n"])[ch["time_s"] > 0.5].mean()

    open_, torsen, locked = (drive_force_n(d) for d in ("open", "torsen", "locked"))
    # open: twice the low side's traction; torsen: (1 + TBR) times it, a little more as the
    # ratio holds for the wheel torques, which also carry the rolling resistance
    assert open_ < torsen < 1.25 * (1.0 + TBR_DRIVE) / 2.0 * open_
    assert torsen < 0.1 * locked
    assert drive_force_n("plate") > torsen  # the plate's preload passes torque regardless


def test_controlled_differential_command_and_actuator():
    model = inputs("diff=active", "diff.lateral_gain_nmpmps2=10", "diff.torque_limit_nm=400"
                   ).diff.model()
    plate = inputs("diff=plate").diff.table()
    # command: the map (plate + 5 N m s/rad x |omega_d|) + 10 N m per m/s^2, within the limit
    expected = plate.lookup(300.0, 2.0) + 5.0 * 2.0 + 10.0 * 8.0
    assert clutch_torque_command_nm(model, 300.0, -2.0, -8.0) == pytest.approx(expected,
                                                                                  rel=1e-9)
    assert clutch_torque_command_nm(model, 3000.0, 0.0, 15.0) == 400.0
    # first-order actuator: a step of the command is followed as 1 - exp(-t / tau), exactly
    # at any step (the corner's 5 ms, the other manoeuvres' 2.5 ms)
    tau = 0.1
    for dt, steps in ((0.0025, 40), (0.005, 20)):  # 0.1 s
        torque = 0.0
        for _ in range(steps):
            torque = clutch_actuator_torque_nm(torque, 100.0, tau, dt)
        assert torque == pytest.approx(100.0 * (1.0 - math.exp(-1.0)), rel=1e-12)
    assert clutch_actuator_torque_nm(3.0, 100.0, 0.0, 0.005) == 100.0  # perfect actuator


@pytest.mark.parametrize("manoeuvre", [("manoeuvre.speed_mps=27.5",), ("manoeuvre=skidpan",),
                                       ("manoeuvre=split_mu",)])
def test_controlled_differential_with_a_perfect_actuator_is_the_plate(manoeuvre):
    """Set to imitate the plate (its map, no other terms, zero lag) the controlled
    differential gives the plate's run; it samples the input torque a step late, so the two
    agree to the integration's own resolution, not to the bit: within 0.01 s and 0.05 m/s^2;
    the lock point within one logged sample (10 ms: 0.025 m/s^2 on the skid pan's 0.2 g ramp,
    2 V a / R at the lock); and 0.05 m/s^2 for a skid pan limit, which the speed shortfall
    backstop ends where the speed stops following the request (0.03 s apart on the plateau
    of the limit)."""
    plate = inputs("diff=plate", *manoeuvre).simulate()
    active = inputs("diff=active", *manoeuvre, *IMITATES_PLATE).simulate()
    for name, tolerance in (("manoeuvre_time_s", 0.01), ("lock_lateral_acceleration_mps2", 0.03),
                            ("lateral_acceleration_limit_mps2", 0.05),
                            ("peak_lateral_acceleration_mps2", 0.05)):
        a, b = getattr(plate.summary, name), getattr(active.summary, name)
        assert (math.isnan(a) and math.isnan(b)) or a == pytest.approx(b, abs=tolerance), name


def test_actuator_lag_costs_traction_on_split_friction():
    """The paper's perfect actuator is an assumption: a 0.1 s clutch lags the launch's torque
    rise, the low-friction wheel spins up first and the car is slower."""
    times = [inputs("diff=active", "manoeuvre=split_mu", *IMITATES_PLATE[:2],
                    f"diff.actuator_time_constant_s={tau}").simulate().summary.manoeuvre_time_s
             for tau in (0.0, 0.02, 0.1)]
    assert times[0] < times[1] < times[2]


def test_road_friction_similarity():
    """Pacejka's similarity method: on a road of m times the friction the peak force is m
    times the file's, the slip stiffness unchanged, and m = 1 is the file to the bit."""
    p = inputs().tyre.coefficients
    fz, kappa = 3000.0, np.linspace(-0.5, 0.5, 2001)
    full = mf_forces(p, np.full_like(kappa, fz), kappa, np.zeros_like(kappa))[0]
    low = np.array([road_tyre_forces(p, 0.3, fz, k, 0.0, 0.0, 20.0, False)[0] for k in kappa])
    assert low.max() == pytest.approx(0.3 * full.max(), rel=1e-9)
    def slip_stiffness(scale):
        fx = [road_tyre_forces(p, scale, fz, k, 0.0, 0.0, 20.0, False)[0] for k in (-1e-6, 1e-6)]
        return (fx[1] - fx[0]) / 2e-6

    assert slip_stiffness(0.3) == pytest.approx(slip_stiffness(1.0), rel=1e-4)
    assert road_tyre_forces(p, 1.0, fz, 0.05, 0.02, 0.0, 20.0, True) == \
        mounted_tyre_forces(p, fz, 0.05, 0.02, 0.0, 20.0, True)


def _linear_understeer_gradient_degpg(run_inputs) -> float:
    """Gillespie, *Fundamentals of Vehicle Dynamics* (1992), Eq. 6-15: K = W_f / C_f - W_r /
    C_r (rad/g) from the static axle loads and the axles' cornering stiffness."""
    v, p = run_inputs.vehicle, run_inputs.tyre.coefficients
    weight = v.mass_kg * GRAVITY_MPS2
    loads = (weight * v.weight_distribution_front, weight * (1.0 - v.weight_distribution_front))

    def axle_stiffness(axle_load):
        alpha = np.array([-1e-4, 1e-4])
        fy = mf_forces(p, np.full(2, axle_load / 2.0), np.zeros(2), alpha)[1]
        return 2.0 * abs(fy[1] - fy[0]) / 2e-4

    return math.degrees(loads[0] / axle_stiffness(loads[0])
                        - loads[1] / axle_stiffness(loads[1]))


@pytest.mark.parametrize("front_share", [0.4, 0.6, 0.7])
def test_steady_circle_understeer_gradient_is_the_linear_value(front_share):
    """At the lowest lateral accelerations (0.7-2 m/s^2) the ISO 4138 gradient of the open car
    agrees with the linear value, for a tyre without its fitted ply-steer offsets (their load
    dependence adds a lateral force with the load transfer); within 0.03 deg/g (the parallel
    steer's and the load transfer's own effects: the transfer's loss of axle cornering
    stiffness grows with a_y^2, and over 1-4 m/s^2 it moves the slick's gradient by 0.04)."""
    run_inputs = inputs("diff=open", "manoeuvre=steady_circle",
                        f"vehicle.weight_distribution_front={front_share}",
                        "+tyre.scaling.LHY=0", "+tyre.scaling.LVY=0",
                        "manoeuvre.linear_range_mps2=[0.7,2.0]")
    summary = run_inputs.simulate().summary
    assert summary.status == "ok"
    assert summary.understeer_gradient_degpg == pytest.approx(
        _linear_understeer_gradient_degpg(run_inputs), abs=0.03)


def test_steady_circle_reaches_the_limit():
    summary = inputs("diff=open", "manoeuvre=steady_circle").simulate().summary
    assert summary.status == "ok" and summary.max_path_error_m <= 0.5
    assert 12.0 < summary.lateral_acceleration_limit_mps2 < 17.0


@pytest.fixture(scope="module")
def liftoffs():
    return {d: inputs(f"diff={d}", "manoeuvre=liftoff",
                      "manoeuvre.initial_lateral_acceleration_mps2=12", *extra).simulate()
            for d, extra in (("open", ()), ("plate", ("diff.ramp_angle_coast_deg=20",)))}


def test_liftoff_is_open_loop_after_the_release(liftoffs):
    """ISO 9816: at t0 the throttle closes in a step, the steering wheel and the gear are held."""
    ch = liftoffs["open"].channels
    after = ch["time_s"] >= 3.0 + 0.1
    assert np.all(ch["throttle"][after] == 0.0)
    assert np.ptp(ch["road_wheel_angle_rad"][after]) < 1e-4  # held (through the steer lag)
    assert np.ptp(ch["gear"][ch["time_s"] >= 3.0]) == 0 and ch["gear"][-1] == 2.0
    summary = liftoffs["open"].summary
    assert summary.initial_lateral_acceleration_mps2 == pytest.approx(12.0, abs=0.05)
    assert summary.max_path_error_m < 1.0 and math.isnan(summary.lateral_acceleration_limit_mps2)


def test_a_coast_ramp_that_locks_harder_tucks_in_less(liftoffs):
    """Off the throttle the engine braking goes through the coast ramp; a plate locking hard
    in coast brakes the outer wheel more and resists the lift-off yaw: a smaller yaw-rate
    ratio than open, and the car runs wider."""
    plate, open_ = liftoffs["plate"].summary, liftoffs["open"].summary
    assert plate.liftoff_yaw_velocity_ratio < open_.liftoff_yaw_velocity_ratio - 0.02
    assert plate.liftoff_path_deviation_m > open_.liftoff_path_deviation_m + 0.1


def _slowing_car(direction: int, yaw_rate_radps, sideslip_rad=lambda t: 0.02 + 0.0 * t,
                 v0_mps: float = 20.0, decel_mps2: float = 1.5, t0_s: float = 3.0,
                 dt_s: float = 0.005) -> dict[str, np.ndarray]:
    """Channels of a car running at v0 until t0, then slowing at ``decel_mps2``, whose yaw
    rate is ``yaw_rate_radps(t, v)`` (a left turn's sign; mirrored for ``direction`` -1),
    its heading the yaw rate's integral and its sideslip ``sideslip_rad(t)`` (a left turn's
    sign, ISO 8855: < 0 with the nose in)."""
    t = np.arange(0.0, t0_s + 4.0 + dt_s / 2, dt_s)
    speed = v0_mps - decel_mps2 * np.clip(t - t0_s, 0.0, None)
    rate = direction * yaw_rate_radps(t, speed)
    heading = np.concatenate(([0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * dt_s)))
    return {"time_s": t, "speed_mps": speed, "yaw_rate_radps": rate, "heading_rad": heading,
            "sideslip_rad": direction * sideslip_rad(t), "path_error_m": np.zeros_like(t)}


@pytest.mark.parametrize("direction", [1, -1])
def test_a_car_that_keeps_its_circle_while_slowing_reads_the_reference(direction):
    """ISO 9816 Annex B against a car on its initial 40 m circle slowing at 1.5 m/s^2: the
    reference motion is the circle at the actual speed, so the yaw velocity and path radius
    ratios are 1, the yaw angle difference and the sideslip changes 0, and the mean
    deceleration is the car's."""
    channels = _slowing_car(direction, lambda t, v: v / 40.0)
    reaction = power_off_reaction(channels, 3.0, 1.0, 3.0, direction)
    assert reaction.yaw_velocity_ratio == pytest.approx(1.0, abs=0.002)
    assert reaction.path_radius_ratio == pytest.approx(1.0, abs=0.002)
    assert reaction.yaw_angle_difference_rad == pytest.approx(0.0, abs=1e-6)
    assert reaction.mean_deceleration_mps2 == pytest.approx(1.5, rel=1e-9)
    assert reaction.sideslip_change_rad == pytest.approx(0.0, abs=1e-12)
    assert reaction.max_sideslip_change_rad == pytest.approx(0.0, abs=1e-12)
    assert reaction.max_sideslip_rad == pytest.approx(-0.02, abs=1e-12)  # nose out: < 0


@pytest.mark.parametrize("direction", [1, -1])
def test_a_car_that_holds_its_yaw_rate_while_slowing_tucks_in_by_the_known_amounts(direction):
    """Yaw rate held at v0 / R while the speed falls (v = v0 - a tau): the yaw velocity ratio
    is v0 / v_tn, the path radius ratio v_tn / v0 and the yaw angle difference the integral of
    r0 (1 - v / v0), r0 a tau^2 / (2 v0). A sideslip bump of 0.05 rad into the turn 2 s after
    the release is the observation period's maximum; a larger one at 3.5 s lies beyond it."""
    v0, a, radius = 20.0, 1.5, 40.0

    def bumps(t):
        return (0.02 - 0.05 * np.exp(-((t - 5.0) / 0.1) ** 2)
                - 0.2 * np.exp(-((t - 6.5) / 0.1) ** 2))

    channels = _slowing_car(direction, lambda t, v: v0 / radius + 0.0 * t, bumps, v0, a)
    for tau in (0.5, 1.0, 1.5):
        reaction = power_off_reaction(channels, 3.0, tau, 3.0, direction)
        vn = v0 - a * tau
        assert reaction.yaw_velocity_ratio == pytest.approx(v0 / vn, rel=1e-9)
        assert reaction.path_radius_ratio == pytest.approx(vn / v0, rel=1e-6)
        assert reaction.yaw_angle_difference_rad == pytest.approx(
            v0 / radius * a * tau**2 / (2.0 * v0), rel=1e-9)
    reaction = power_off_reaction(channels, 3.0, 1.0, 3.0, direction)
    assert reaction.max_sideslip_rad == pytest.approx(0.05 - 0.02, abs=1e-4)
    assert reaction.max_sideslip_change_rad == pytest.approx(0.05, abs=1e-4)


def test_max_power_engine_speed_is_the_power_curve_peak():
    """A linear torque segment T = a + b w has its power peak at w = -a / (2 b) when that lies
    inside it: the default map's 255 -> 225 N m over 7,500-8,500 rpm peaks at 8,000 rpm; a
    map whose power rises to its last point peaks there."""
    car = car_constants(inputs())
    assert max_power_engine_speed_radps(car) * 30.0 / math.pi == pytest.approx(8000.0, rel=1e-12)
    rising = car._replace(engine_full_load_nm=(150.0, 230.0, 265.0, 270.0, 260.0, 250.0))
    assert max_power_engine_speed_radps(rising) == car.engine_speed_radps[-1]


def _preset_values(key: str) -> list:
    """The values ``conf/experiment/liftoff.yaml`` sweeps ``key`` over."""
    params = OmegaConf.load(ROOT / "conf/experiment/liftoff.yaml").hydra.sweeper.params
    return [v for v in parse_override(f"{key}={params[key]}").sweep_iterator()]


@pytest.mark.parametrize("diff", ["open", "locked", "vcp"])
def test_liftoff_gear_follows_clause_8_2_at_every_level_of_the_preset(diff):
    """ISO 9816 clause 8.2 at each level of +experiment=liftoff: at t0 the gear is not first,
    the engine runs at most 80 % of its maximum-power speed, and the gear below would not
    (or is first); the gear is held all through the run. The preset runs every level in the
    gear above as well, so the level before any gear change is run in both gears."""
    assert sorted(_preset_values("manoeuvre.gear_above_rule")) == [0, 1]
    gears = []
    for level in _preset_values("manoeuvre.initial_lateral_acceleration_mps2"):
        for above in (0, 1):
            run_inputs = inputs(f"diff={diff}", "manoeuvre=liftoff",
                                f"manoeuvre.initial_lateral_acceleration_mps2={level}",
                                f"manoeuvre.gear_above_rule={above}")
            result = run_inputs.simulate()
            car, summary = car_constants(run_inputs), result.summary
            limit = ENGINE_SPEED_FRACTION_OF_MAX_POWER * max_power_engine_speed_radps(car)
            gear = int(summary.liftoff_gear)
            assert summary.status == "ok" and np.ptp(result.channels["gear"]) == 0
            assert gear >= 2 and summary.liftoff_engine_speed_radps <= limit
            if above == 0:
                below = summary.liftoff_engine_speed_radps * car.overall_ratios[gear - 2] \
                    / car.overall_ratios[gear - 1]
                assert gear == 2 or below > limit
                gears.append(gear)
            else:
                assert gear == gears[-1] + 1
    assert gears == sorted(gears)  # never a lower gear at a higher level


def test_steady_circle_sideslip_and_roll_gradients_are_the_linear_values():
    """The ISO 4138 sideslip and roll angle gradients at the lowest lateral accelerations
    (0.7-2 m/s^2) against the linear two-track model (tyre without its ply-steer offsets):
    d(beta)/d(a_y) = -m l_f / (L C_r) (the steady turn's sideslip beta = l_r / R - alpha_r,
    Gillespie, *Fundamentals of Vehicle Dynamics*, Ch. 6, at constant radius; C_r the rear
    axle's cornering stiffness) and d(phi)/d(a_y) =
    m_s h_s / (K_phi - m_s h_s g) (the steady roll of lsd_core.vehicle, no wheel lifted);
    within 3 % and 1 % (the sideslip line bends with the load transfer's loss of rear axle
    stiffness already below 2 m/s^2: it reads 1.8 % steeper). The characteristic speed
    follows from the understeer gradient: v_ch^2 = L / K."""
    run_inputs = inputs("diff=open", "manoeuvre=steady_circle", "+tyre.scaling.LHY=0",
                        "+tyre.scaling.LVY=0", "manoeuvre.linear_range_mps2=[0.7,2.0]")
    summary = run_inputs.simulate().summary
    car, p = car_constants(run_inputs), run_inputs.tyre.coefficients
    rear_load = car.mass_kg * GRAVITY_MPS2 * car.cg_to_front_m / car.wheelbase_m
    alpha = np.array([-1e-4, 1e-4])
    fy = mf_forces(p, np.full(2, rear_load / 2.0), np.zeros(2), alpha)[1]
    c_rear = 2.0 * abs(fy[1] - fy[0]) / 2e-4
    sideslip = -car.mass_kg * car.cg_to_front_m / (car.wheelbase_m * c_rear)
    ms_hs = car.sprung_mass_kg * car.sprung_height_above_axis_m
    roll_stiffness = car.roll_stiffness_front_nmprad + car.roll_stiffness_rear_nmprad
    roll = ms_hs / (roll_stiffness - ms_hs * GRAVITY_MPS2)
    assert summary.sideslip_gradient_degpg == pytest.approx(
        math.degrees(sideslip * GRAVITY_MPS2), rel=0.03)
    assert summary.roll_gradient_degpg == pytest.approx(
        math.degrees(roll * GRAVITY_MPS2), rel=0.01)
    understeer = math.radians(summary.understeer_gradient_degpg) / GRAVITY_MPS2
    assert summary.characteristic_speed_mps == pytest.approx(
        math.sqrt(car.wheelbase_m / understeer), rel=0.02)
    assert math.isnan(summary.critical_speed_mps)


@pytest.mark.parametrize(("overrides", "key"), [
    (("manoeuvre=liftoff", "manoeuvre.initial_lateral_acceleration_mps2=17"),
     "manoeuvre.initial_lateral_acceleration_mps2=17.0: must give a start the car can hold"),
    (("manoeuvre=liftoff", "manoeuvre.run_after_release_s=2.5"),
     "manoeuvre.run_after_release_s=2.5: must be between 3 and 10 s (at least the longest"),
    (("manoeuvre=liftoff", "manoeuvre.response_times_s=[1.0,0]"),
     "manoeuvre.response_times_s=[1.0, 0.0]: must be one or more times"),
    (("manoeuvre=liftoff", "manoeuvre.gear_above_rule=5"),
     "manoeuvre.gear_above_rule=5: must be at most 4 here: clause 8.2 chooses gear 2 of 6"),
    (("manoeuvre=liftoff", "manoeuvre.gear_above_rule=6"),
     "manoeuvre.gear_above_rule=6: must be a whole number of gears, 0 to 5"),
    (("manoeuvre=split_mu", "manoeuvre.low_friction_scale=1.2"),
     "manoeuvre.low_friction_scale=1.2: must be between 0 and 1"),
    (("manoeuvre=steady_circle", "manoeuvre.linear_range_mps2=[4.0,1.0]"),
     "manoeuvre.linear_range_mps2=[4.0, 1.0]: must be [low, high]"),
])
def test_bad_inputs_of_the_new_tests_are_one_line(overrides, key):
    with pytest.raises(ParameterError) as err:
        inputs("diff=open", *overrides).simulate()
    assert str(err.value).startswith(key) and "\n" not in str(err.value)


def test_each_manoeuvre_sets_the_numbers_it_declares(split_mu, liftoffs):
    """What summary_numbers declares (the optimiser checks objectives against it before any
    trial) is what a finished run of each manoeuvre sets: a number there, NaN elsewhere."""
    runs = {"corner": inputs("diff=open", "manoeuvre.speed_mps=15"),
            # the plate: a differential that locks, so the skid pan's lock point is a number
            "skidpan": inputs("diff=plate", "manoeuvre=skidpan"),
            "steady_circle": inputs("diff=open", "manoeuvre=steady_circle")}
    results = {kind: run.simulate() for kind, run in runs.items()}
    results |= {"split_mu": split_mu["open"], "liftoff": liftoffs["open"]}
    runs |= {"split_mu": inputs("diff=open", "manoeuvre=split_mu"),
             "liftoff": inputs("diff=open", "manoeuvre=liftoff",
                               "manoeuvre.initial_lateral_acceleration_mps2=12")}
    for kind, result in results.items():
        assert result.summary.status == "ok", kind
        declared = set(summary_numbers(runs[kind].manoeuvre))
        finite = {n for n in SUMMARY_NUMBERS if math.isfinite(getattr(result.summary, n))}
        # an understeering car has a characteristic speed, not a critical one
        assert finite == declared - {"critical_speed_mps"}, kind
    assert "manoeuvre_time_s" not in summary_numbers(runs["liftoff"].manoeuvre)
    assert "liftoff_yaw_velocity_ratio" not in summary_numbers(runs["corner"].manoeuvre)
