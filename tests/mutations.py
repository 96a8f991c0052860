"""Mutation check: plant one plausible bug at a time in a scratch copy and see which tests fail.

    python tests/mutations.py [--only NAME ...] [--jobs 2] [--out outputs/mutations]

Not part of the test run (pytest collects ``test_*.py`` only). Each mutation replaces one
exact snippet of the source (it must occur exactly once) in a scratch copy of the tracked
files, runs the tests that could see it (the physics tests, or the store tests for a store
bug; never ``tests/regression/``, which pins this car's own outputs) and lists the tests that
failed. The list covers every equation of docs/equations.md and the kinds of bug a
simulation study meets (signs, units, state, stored results).
A mutation no test catches is a gap in the tests. Writes ``report.md`` and ``report.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import NamedTuple

ROOT = Path(__file__).resolve().parent.parent
PHYSICS = ["tests/test_tyre.py", "tests/test_tir.py", "tests/test_differential.py",
           "tests/test_properties.py", "tests/test_vehicle.py", "tests/test_driver.py",
           "tests/test_path.py", "tests/test_simulate.py", "tests/test_standard_tests.py"]
STORE = ["tests/test_pipeline.py", "tests/test_faults.py"]
SLURM = "tests/test_slurm.py::test_"


class Mutation(NamedTuple):
    name: str
    equation: str  # the docs/equations.md row (or the kind of bug) it breaks
    path: str
    old: str
    new: str
    tests: tuple[str, ...] = tuple(PHYSICS)


D, P, VC, TO = ("lsd_core/differential.py", "lsd_core/differentials/plate.py",
                "lsd_core/differentials/viscous.py", "lsd_core/differentials/torsen.py")
LO = "lsd_core/manoeuvres/liftoff.py"
T, VE, DR, PA, S = ("lsd_core/tyre.py", "lsd_core/vehicle.py", "lsd_core/driver.py",
                    "lsd_core/path.py", "lsd_core/simulate.py")
MUTATIONS = [
    # the differentials and tests beyond the paper
    Mutation("torque bias ratio as a fraction", "torque bias ratio", TO,
             "(torque_bias_ratio - 1.0) / (\n        torque_bias_ratio + 1.0)",
             "(torque_bias_ratio - 1.0) / (\n        torque_bias_ratio + 0.0)"),
    Mutation("clutch command without its lateral term", "controlled clutch", D,
             "+ diff.lateral_gain_nmpmps2 * abs(lateral_acceleration_mps2),",
             "+ 0.0 * abs(lateral_acceleration_mps2),"),
    Mutation("actuator at half speed", "controlled clutch", D,
             "math.expm1(-dt_s / time_constant_s)", "math.expm1(-0.5 * dt_s / time_constant_s)"),
    Mutation("similarity without the slip scaling", "road friction (similarity)", T,
             "fx, fy, mz = mounted_tyre_forces(p, fz_n, kappa / friction_scale,",
             "fx, fy, mz = mounted_tyre_forces(p, fz_n, kappa,"),
    Mutation("saturation gains not scaled to the road", "slip saturation on split friction", S,
             "road = car.road_friction_scale[0 if over_left >= over_right else 1] ** 2",
             "road = car.road_friction_scale[0 if over_left >= over_right else 1] ** 0"),
    Mutation("lift-off keeps steering", "lift-off: steer held", S,
             "return (Commands(held, 0.0,", "return (Commands(held + 0.001 * state[R], 0.0,"),
    Mutation("lift-off reads at t0", "lift-off: reaction at t0 + 1 s", LO,
             "t0, tn = release_time_s, release_time_s + response_time_s",
             "t0, tn = release_time_s, release_time_s + 0.1 * response_time_s"),
    Mutation("lift-off reference at the initial speed", "lift-off: reference motion", LO,
             "ref_rate = at(yaw_rate, t0) * np.interp(ref_t, t, speed) / v0",
             "ref_rate = at(yaw_rate, t0) + 0.0 * ref_t"),
    Mutation("lift-off sideslip maximum over the whole run", "lift-off: observation period",
             LO, "window = (t >= t0) & (t <= t0 + observation_period_s)", "window = t >= t0"),
    Mutation("lift-off gear free to shift", "lift-off: clause 8.2 gear", S,
             "if not task.holds_gear and shift_left == 0.0:",
             "if shift_left == 0.0:"),
    Mutation("lift-off gear without the engine speed rule", "lift-off: clause 8.2 gear", LO,
             "if engine_speed_radps(g) <= limit), None)", "if g > 0), None)"),
    Mutation("steady circle roll gradient of the steer", "ISO 4138 steady-state values",
             "lsd_core/manoeuvres/steady_circle.py",
             'roll_gradient_degpg=line("roll_rad")[0],',
             'roll_gradient_degpg=line("road_wheel_angle_rad")[0],'),
    # differentials
    Mutation("mean radius 1/2", "Eqs. 1-2 friction radius", P,
             "return (2.0 / 3.0) * (r_outer_m**3", "return 0.5 * (r_outer_m**3"),
    Mutation("ramp friction sign", "Eq. 1 ramp thrust", P,
             "return (c - ramp_friction * s) / (", "return (c + ramp_friction * s) / ("),
    Mutation("ramp torque without Z_f", "Eq. 1 ramp locking torque", P,
             "* mu_p * friction_faces * clutch_mean_radius_m(r_outer_m, r_inner_m))\n\n\ndef "
             "plate_preload", "* mu_p * clutch_mean_radius_m(r_outer_m, r_inner_m))\n\n\ndef "
             "plate_preload"),
    Mutation("preload without A_p", "Eq. 2 preload locking torque", P,
             "+ housing_friction * np.abs(t_d_nm))", "+ 0.0 * housing_friction * np.abs(t_d_nm))"),
    Mutation("critical torque slope", "T_dd, T_dc", P,
             "slope = ramp - housing_friction", "slope = ramp + housing_friction"),
    Mutation("regions swapped", "Eqs. 1-2 regions", P,
             "return np.maximum(ramp, preload)", "return np.minimum(ramp, preload)"),
    Mutation("drive and coast ramps swapped", "Eqs. 1-2 regions (drive/coast)", P,
             "np.where(t_d >= 0.0, self.ramp_angle_drive_deg,\n"
             "                                    self.ramp_angle_coast_deg)",
             "np.where(t_d >= 0.0, self.ramp_angle_coast_deg,\n"
             "                                    self.ramp_angle_drive_deg)"),
    Mutation("plate friction not even", "Eq. 3", P,
             "np.tanh(c_mu2_s_per_rad * np.abs(omega_d_radps))",
             "np.tanh(c_mu2_s_per_rad * omega_d_radps)"),
    Mutation("plate friction rpm unit", "Eq. 3 (rpm at the edge)", P,
             "self.c_mu2_per_rpm * RPM_PER_RADPS", "self.c_mu2_per_rpm"),
    Mutation("VC gap factor", "Eq. 4 Newtonian", VC,
             "(r_outer_m**4 - r_inner_m**4) / (2.0 * gap_m))",
             "(r_outer_m**4 - r_inner_m**4) / gap_m)"),
    Mutation("VC radial integrand", "Eq. 4 shear thinning", VC,
             "2.0 * math.pi * r**2 * nu * shear_rate", "2.0 * math.pi * r**3 * nu * shear_rate"),
    Mutation("Cross model", "Cross (1965)", VC,
             "nu_zero_m2ps / (1.0 + (np.abs(shear_rate_1ps)", "nu_zero_m2ps / (2.0 + (np.abs("
             "shear_rate_1ps)"),
    Mutation("VCP only its plate", "Eqs. 5-6", D,
             "total = torque if total is None else total + torque",
             "total = torque if total is None else total"),
    Mutation("table interpolation", "look-up tables", D,
             "((1.0 - fv) * t[i, j] + fv * t[i, j + 1])", "((1.0 - fv) * t[i, j] + fv * t[i, j])"),
    Mutation("driveline inertia", "driveline", D,
             "/ (j_input_kgm2\n                                                                "
             "   + 2.0 * j_wheel_kgm2)", "/ (j_input_kgm2\n                                    "
             "                               + j_wheel_kgm2)"),
    Mutation("torque split sign", "torque split", D,
             "return ((0.5 * (t_d_nm - t_bias_nm) + t_road_left_nm)",
             "return ((0.5 * (t_d_nm + t_bias_nm) + t_road_left_nm)"),
    Mutation("break-free threshold", "lock-up (break free)", D,
             "        if abs(t_hold) > t_lock_nm:", "        if abs(t_hold) > 2.0 * t_lock_nm:"),
    Mutation("no merge on sticking", "lock-up (stick at the mean)", D,
             "        return STUCK, mean, mean", "        return STUCK, omega_left_radps, "
             "omega_right_radps"),
    # tyre
    Mutation("Magic Formula E term", "Magic Formula sine", T,
             "return d * math.sin(c * math.atan(bx - e * (bx - math.atan(bx))))",
             "return d * math.sin(c * math.atan(bx - e * bx))"),
    Mutation("Ex drive/brake asymmetry", "pure longitudinal Fx0", T,
             "* (1.0 - p.PEX4 * _sgn(kappa_x))", "* (1.0 + p.PEX4 * _sgn(kappa_x))"),
    Mutation("Kx load exponent", "pure longitudinal Fx0 (Kx)", T,
             "* math.exp(p.PKX3 * dfz)", "* math.exp(0.0 * dfz)"),
    Mutation("mu_y load sensitivity", "pure lateral Fy0 (mu_y)", T,
             "muy = ((p.PDY1 + p.PDY2 * dfz)", "muy = ((p.PDY1 - p.PDY2 * dfz)"),
    Mutation("MF 6.1 Ky shape", "pure lateral Fy0 (Ky, MF 6.1)", T,
             "* math.sin(p.PKY4 * math.atan(", "* math.sin(0.9 * p.PKY4 * math.atan("),
    Mutation("MF 5.2 Ky shape", "pure lateral Fy0 (Ky, MF 5.2)", T,
             "ky = (p.PKY1 * fz0 * _sin_2atan(fz / (p.PKY2 * fz0))",
             "ky = (p.PKY1 * fz0 * _sin_2atan(fz / (p.PKY2 * fz0 * 1.2))"),
    Mutation("friction power without its lateral term", "friction power (tyre work)", T,
             "return abs(fx_n * vsx_mps) + abs(fy_n * vsy_mps)", "return abs(fx_n * vsx_mps)"),
    Mutation("tyre work from the wheel speed alone", "friction power (tyre work)", VE,
             "friction_power_w(fx, fy, vcx - state[W_FL + i] * c.wheel_radius_m,",
             "friction_power_w(fx, fy, state[W_FL + i] * c.wheel_radius_m,"),
    Mutation("a standard test's numbers left undeclared", "summary numbers (optimiser)", S,
             "            *(m.name for m in manoeuvre.measured))", "            )"),
    Mutation("a limit declared for every manoeuvre", "summary numbers (optimiser)", S,
             "if math.isfinite(man.end_path_error_m)\n              else ()",
             "if True\n              else ()"),
    Mutation("Gxa without its cosine", "combined slip Gxa (Bxa)", T,
             "* _cos_atan(p.RBX2 * kappa) * p.LXAL", "* p.LXAL"),
    Mutation("Gyk without its cosine", "combined slip Gyk (Byk)", T,
             "* _cos_atan(p.RBY2 * (alpha_s - p.RBY3))", ""),
    Mutation("SVyk kappa shape", "combined slip SVyk", T,
             "math.sin(p.RVY5 * math.atan(p.RVY6 * kappa))",
             "math.sin(p.RVY5 * math.atan(p.RVY6 * 0.5 * kappa))"),
    Mutation("Mz equivalent slip without kappa", "aligning moment (equivalent slips)", T,
             "ratio = (kx / ky_safe) ** 2 * kappa**2", "ratio = 0.0 * kappa**2"),
    Mutation("Mz trail without cos(alpha)", "aligning moment (t)", T,
             "* math.atan(bta - et * (bta - math.atan(bta)))) * cos_a",
             "* math.atan(bta - et * (bta - math.atan(bta))))"),
    Mutation("MF 6.1 camber", "camber per version", T,
             "gs = math.sin(gamma)", "gs = 2.0 * math.sin(gamma)"),
    Mutation("degressive friction scaling", "friction scaling (MF 6.1)", T,
             "return (lmux, lmuy, a_mu * lmux / (1.0 + (a_mu - 1.0) * lmux),",
             "return (lmux, lmuy, lmux * 1.0 / (1.0 + 0.0 * lmux),"),
    Mutation("peak slip condition", "peak slip ratio", T,
             "target = math.tan(math.pi / (2.0 * c))", "target = math.tan(math.pi / (2.2 * c))"),
    Mutation("slip regularisation", "slip ratio and slip angle", T,
             "vx_abs = max(abs(vcx_mps), vx_low_mps)", "vx_abs = abs(vcx_mps) + vx_low_mps"),
    # vehicle
    Mutation("roll without gravity term", "lateral-roll equations", VE,
             "roll_moment = ms * GRAVITY_MPS2 * hs * phi - suspension_roll_moment_nm",
             "roll_moment = 0.0 * GRAVITY_MPS2 * hs * phi - suspension_roll_moment_nm"),
    Mutation("yaw inertia", "yaw equation", VE,
             "dstate[R] = sum_mz / c.yaw_inertia_kgm2", "dstate[R] = sum_mz / (1.2 * "
             "c.yaw_inertia_kgm2)"),
    Mutation("drag left out of the load transfer", "wheel loads (longitudinal)", VE,
             "(c.mass_kg * state[AXF] + aero_drag_n(c, vx))", "(c.mass_kg * state[AXF])"),
    Mutation("roll stiffness front and rear swapped", "wheel loads (roll split)", VE,
             "roll_stiffness_front_nmprad=k_front * self.roll_stiffness_nmprad,\n"
             "            roll_stiffness_rear_nmprad=(1.0 - k_front) * self.roll_stiffness_nmprad",
             "roll_stiffness_front_nmprad=(1.0 - k_front) * self.roll_stiffness_nmprad,\n"
             "            roll_stiffness_rear_nmprad=k_front * self.roll_stiffness_nmprad"),
    Mutation("roll centre front uses rear", "wheel loads (roll centre)", VE,
             "(ms_front * c.roll_centre_front_m", "(ms_front * c.roll_centre_rear_m"),
    Mutation("engine coast torque lost", "engine torque", VE,
             "return throttle * full + (1.0 - throttle) * coast",
             "return throttle * full + (1.0 - throttle) * 0.0 * coast"),
    Mutation("coast efficiency", "engine torque (driveline losses)", VE,
             "else 1.0 / c.driveline_efficiency", "else c.driveline_efficiency"),
    Mutation("drag left out of the body", "drag", VE,
             "ax_cg = (sum_fx - aero_drag_n(c, vx)) / c.mass_kg", "ax_cg = sum_fx / c.mass_kg"),
    Mutation("no rolling resistance", "rolling resistance", VE,
             "return c.rolling_resistance_coefficient * max(fz_n, 0.0)",
             "return 0.0 * max(fz_n, 0.0)"),
    Mutation("tyre forces to body axes", "tyre forces to body axes", VE,
             "fyb = fx * sin_d + fy * cos_d", "fyb = fy * cos_d"),
    Mutation("wheel-centre velocity", "wheel-centre velocities", VE,
             "vwx, vwy = state[VX] - state[R] * yi, state[VY] + state[R] * xi",
             "vwx, vwy = state[VX] + state[R] * yi, state[VY] + state[R] * xi"),
    Mutation("slip does not lag", "lagging slip (relaxation length)", T,
             "return max(abs(vcx_mps), vx_low_mps) / sigma_m",
             "return 0.0 * max(abs(vcx_mps), vx_low_mps) / sigma_m"),
    Mutation("a lifted wheel's axle keeps its roll moment", "load transfer with a lifted wheel",
             VE, "carried = transfer * track_m - link_moment_nm",
             "carried = suspension_moment_nm"),
    Mutation("steady roll start", "steady states (start)", VE,
             "roll_stiffness - ms_hs * GRAVITY_MPS2))", "roll_stiffness))"),
    Mutation("steady roll on two wheels at the angle it widens to", "steady states (start)", VE,
             "        if (f > 0.0) == (linear_rad > 0.0):\n"
             "            break  # held: the balance is in [lo, hi], on three wheels or four\n"
             "        if lifted == 2:\n            return math.nan\n",
             "        if lifted == 2:\n            return math.nan\n"
             "        if (f > 0.0) == (linear_rad > 0.0):\n            break\n"),
    Mutation("two wheels go on", "load transfer with a lifted wheel", S,
             "if aux[A_AXLES_LIFTED] >= 2.0:", "if aux[A_AXLES_LIFTED] >= 3.0:"),
    # driver
    Mutation("yaw rate fed back with the wrong sign", "yaw rate feedback", DR,
             "- gains.yaw_rate_gain_s * yaw_rate_error)",
             "+ gains.yaw_rate_gain_s * yaw_rate_error)"),
    Mutation("course error sign", "path steering feedback", DR,
             "(course_rad - line_heading + math.pi)",
             "(line_heading - course_rad + math.pi)"),
    Mutation("feedback on the path's own heading", "steered line heading", DR,
             "line_heading = mean_heading_rad(path, s_m - half, s_m + half)",
             "line_heading = mean_heading_rad(path, s_m, s_m)"),
    Mutation("path gains fixed at every speed", "path gains scheduled with speed", DR,
             "    speed = max(speed_mps, SCHEDULE_MIN_SPEED_MPS)", "    speed = reference"),
    Mutation("lookahead not scheduled", "path gains scheduled with speed", DR,
             "gains.lookahead_distance_m * speed / reference", "gains.lookahead_distance_m"),
    Mutation("start integral for the reference speed's gain", "path gains scheduled with speed", S,
             "k_i = scheduled_path_gains(gains, car.wheelbase_m, speed).integral_gain_radpms",
             "k_i = gains.path_error_integral_gain_radpms"),
    Mutation("rear axle carries the whole turn's force", "steady-state sideslip", DR,
             "* curvature_1pm * car.cg_to_front_m\n                  / car.wheelbase_m)",
             "* curvature_1pm)"),
    Mutation("steady-state sideslip without its kinematic part", "steady-state sideslip", DR,
             "return car.cg_to_rear_m * curvature_1pm + alpha_rear",
             "return 0.0 * curvature_1pm + alpha_rear"),
    Mutation("axle slip bound at the smaller tyre's peak", "steady-state sideslip", DR,
             "high = max(toward * side_force_peak_tan(left, toward)",
             "high = min(toward * side_force_peak_tan(left, toward)"),
    Mutation("axle's right tyre not mirrored", "steady-state sideslip", DR,
             "f_right, k_right = side_force_on_curve_n(right, -tan_alpha)\n"
             "    return f_left - f_right,",
             "f_right, k_right = side_force_on_curve_n(right, tan_alpha)\n"
             "    return f_left + f_right,"),
    Mutation("side force slope without its curvature's term", "steady-state sideslip", T,
             "* curve.b * (1.0 - e + e / (1.0 + bx * bx))", "* curve.b"),
    Mutation("start on the car's own course", "steady-state sideslip", S,
             "course = _course_rad(path, gains, car, tyre.coefficients, state, loads[2], "
             "loads[3], s_m)", "course = state[PSI] + math.atan2(state[VY], state[VX])"),
    Mutation("course share reversed", "steady-state sideslip", DR,
             "return heading_rad + (1.0 - share) * sideslip_rad + share * model_sideslip_rad",
             "return heading_rad + share * sideslip_rad + (1.0 - share) * model_sideslip_rad"),
    Mutation("feedforward without understeer", "curvature feedforward", DR,
             "(wheelbase_m + gains.understeer_gradient_radpmps2 * speed_mps**2) * ahead",
             "wheelbase_m * ahead"),
    Mutation("front slip limit off", "steer within the front peak slip", DR,
             "    reach = factor * peak_slip_angle_rad", "    reach = 100.0 * peak_slip_angle_rad"),
    Mutation("saturation before the clamp", "PI throttle with slip saturation", DR,
             "demand = min(max(raw, 0.0), 1.0)\n    throttle = demand * scale",
             "demand = min(max(raw * scale, 0.0), 1.0)\n    throttle = demand"),
    Mutation("saturation without its integral", "slip saturation PI (holds the peak)", DR,
             "integral = min(max(integral + rate_per_s * error * dt_s, 0.0), 1.0)",
             "integral = min(max(integral, 0.0), 1.0)"),
    Mutation("saturation integral unclamped", "slip saturation PI (anti-windup)", DR,
             "integral = min(max(integral + rate_per_s * error * dt_s, 0.0), 1.0)",
             "integral = integral + rate_per_s * error * dt_s"),
    Mutation("saturation reads a rear wheel", "PI throttle (driven wheels)", S,
             "_slip_over_peak(car, tyre, aux, 1)\n",
             "_slip_over_peak(car, tyre, aux, 3)\n"),
    Mutation("no anti-windup", "PI throttle (integrator holds)", DR,
             "<= integral_band_mps and not (pushing_up or pushing_down):",
             "<= integral_band_mps:"),
    Mutation("integral band ignored", "PI throttle (conditional integration)", DR,
             "if abs(speed_error_mps) <= integral_band_mps and not (pushing_up",
             "if not (pushing_up"),
    Mutation("upshift late", "gear choice", DR,
             "driven_wheel_speed_radps * overall_ratios[gear] > upshift_radps:",
             "driven_wheel_speed_radps * overall_ratios[gear] > 1.2 * upshift_radps:"),
    # path and simulator
    Mutation("lateral error sign on arcs", "path projection", PA,
             "lateral = (abs(inv) - math.hypot(dx, dy))", "lateral = (math.hypot(dx, dy) - "
             "abs(inv))"),
    Mutation("arc geometry", "path: chained straights and arcs", PA,
             "y0 - inv * (math.cos(heading) - math.cos(heading0))",
             "y0 + inv * (math.cos(heading) - math.cos(heading0))"),
    Mutation("projection skips a segment by its start alone", "path projection", PA,
             "y_m - path.y0_m[i]) - path.length_m[i] > best_cost)):",
             "y_m - path.y0_m[i]) > best_cost)):", ("tests/test_track.py", "tests/test_path.py")),
    Mutation("biarc joint on the wrong side", "circuits: biarc spline", "lsd_core/track.py",
             "joint = 0.5 * (p0 + p1) + 0.5 * d[:, None] * (t0 - t1)",
             "joint = 0.5 * (p0 + p1) - 0.5 * d[:, None] * (t0 - t1)", ("tests/test_track.py",)),
    Mutation("brakes share the torque equally", "brakes", VE,
             "full = c.brake_torque_front_nm if wheel < 2 else c.brake_torque_rear_nm",
             "full = 0.5 * (c.brake_torque_front_nm + c.brake_torque_rear_nm)",
             ("tests/test_brakes.py",)),
    Mutation("brake slip saturation acts on the rear wheels only", "brake pedal", S,
             "        for i in range(4):\n            pair = ",
             "        for i in range(2, 4):\n            pair = ",
             ("tests/test_brakes.py",)),
    Mutation("pedal feedforward without the drag", "lap", DR,
             "            + aero_drag_n(car, speed_mps)",
             "            + 0.0 * aero_drag_n(car, speed_mps)",
             ("tests/test_lap.py",)),
    Mutation("pedal feedforward without the rotating parts", "lap", DR,
             "need = (equivalent_mass_kg(car, overall_ratio) * acceleration_mps2",
             "need = (car.mass_kg * acceleration_mps2", ("tests/test_lap.py",)),
    Mutation("track limit at the axle's outer wheel", "lap: track limits", S,
             "if offset - 0.5 * track > left or -offset - 0.5 * track > right:",
             "if offset + 0.5 * track > left or -offset + 0.5 * track > right:",
             ("tests/test_lap.py",)),
    Mutation("track limit at the CG only", "lap: track limits", S,
             "        offset = e_m + arm * lean", "        offset = e_m + 0.0 * arm * lean",
             ("tests/test_lap.py",)),
    Mutation("energy account without the differential's friction", "lap: energy balance", VE,
             "* case_speed + 0.5 * t_bias * omega_d", "* case_speed + 0.0 * t_bias * omega_d",
             ("tests/test_lap.py",)),
    Mutation("braking in a turn without the friction ellipse", "quasi-steady envelope: braking",
             "lsd_core/speed_profile.py", "grip[i] *= math.sqrt(1.0 - used * used)",
             "grip[i] *= 1.0", ("tests/test_speed_profile.py",)),
    Mutation("braking in a turn judges the outer wheels only",
             "quasi-steady envelope: braking", "lsd_core/speed_profile.py",
             "if share[i] > 0.0 and judges_wheel(loads[i], pair):",
             "if share[i] > 0.0 and loads[i] >= 0.5 * pair:", ("tests/test_speed_profile.py",)),
    Mutation("engine-limited drive without the rotating parts", "quasi-steady envelope: drive",
             "lsd_core/speed_profile.py",
             "best = max(best, (force - resistance) / equivalent_mass_kg(car, ratio))",
             "best = max(best, (force - resistance) / car.mass_kg)",
             ("tests/test_speed_profile.py",)),
    Mutation("lap speed table one arc late", "lap", "lsd_core/manoeuvres/lap.py",
             "arc = (np.arange(path.s0_m.size) - before) % circuit.length_m.size",
             "arc = (np.arange(path.s0_m.size) - before - 1) % circuit.length_m.size",
             ("tests/test_lap.py",)),
    Mutation("driver sampled every step", "driver: sampled controller", S,
             "    return steps\n", "    return 1\n", ("tests/test_lap.py",)),
    Mutation("shift without neutral", "gear choice", S,
             "ratio = 0.0 if shift_left > 0.0 else car.overall_ratios[gear]",
             "ratio = car.overall_ratios[gear]", ("tests/test_gears.py",)),
    Mutation("braking limit ignores the balance", "quasi-steady envelope: brake balance",
             "lsd_core/speed_profile.py",
             "share[i] = 0.5 * (front_share if axle == 0 else 1.0 - front_share)",
             "share[i] = 0.25", ("tests/test_speed_profile.py",)),
    Mutation("RK4 weights", "RK4", S,
             "(k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])", "(k1[i] + 2.0 * k2[i] + k3[i] + "
             "2.0 * k4[i])"),
    Mutation("fast lags stepped by RK4 alone", "RK4 with ETDRK4 for a fast lagging slip", S,
             "LAG_FACTOR_FROM = 2.0", "LAG_FACTOR_FROM = 1e9"),
    Mutation("ETDRK4 stage c from the step start", "RK4 with ETDRK4 for a fast lagging slip", S,
             "tmp[i] = lag[L_E2, j] * lag[L_STAGE2, j] + lag[L_Q, j] * (2.0 * k3[i] - k1[i])",
             "tmp[i] = lag[L_E2, j] * state[i] + lag[L_Q, j] * (2.0 * k3[i] - k1[i])"),
    Mutation("ETDRK4 weight f3 for f1", "RK4 with ETDRK4 for a fast lagging slip", S,
             "lag[L_F3, j] = scale * (-4.0 - 3.0 * z - z * z + e * (4.0 - z))",
             "lag[L_F3, j] = scale * (-4.0 - z + e * (4.0 - 3.0 * z + z * z))"),
    Mutation("finish time not interpolated", "manoeuvre time", S,
             "finish_time = t_prev + dt * (total_length - s_prev) / (s - s_prev)",
             "finish_time = t_prev + dt"),
    Mutation("clutch controller sampled every step", "controlled clutch", S,
             "            command = _clutch_command_nm(diff, state, aux)\n",
             "        command = _clutch_command_nm(diff, state, aux)\n"),
    Mutation("the limit the cycle's top", "lateral acceleration limit", S,
             "sustained = _window_mean(window, tally, abs(aux[A_AY]))",
             "sustained = abs(aux[A_AY])"),
    Mutation("the limit's mean never forgets", "lateral acceleration limit", S,
             "    if count >= n:\n        tally[0] -= window[k]\n",
             "    if count >= n:\n        tally[0] -= 0.0 * window[k]\n"),
    # store
    Mutation("cache check skips the checksum", "store: cache hit", "pipeline/job/run.py",
             "storage.verified_provenance(run_dir) is not None",
             "(run_dir / storage.PROVENANCE).is_file()", tuple(STORE)),
    Mutation("corrupt run not moved aside", "store: recovery", "pipeline/job/storage.py",
             "        os.rename(run_dir, aside / run_id)", "        shutil.rmtree(aside)",
             tuple(STORE)),
    Mutation("run id ignores the circuit files", "store: run identity",
             "pipeline/job/identity.py",
             '        physics["manoeuvre"][f"{key}_sha256"] = file_sha256(path)',
             "        pass", ("tests/test_lap.py",)),
    Mutation("run id ignores the solver", "store: run identity", "pipeline/job/identity.py",
             "build.plain(source[group]) for group in build.PHYSICS_GROUPS}",
             "build.plain(source[group]) for group in build.PHYSICS_GROUPS[:-1]}", tuple(STORE)),
    Mutation("launcher's plain data shared with the job's physics", "store: run identity",
             "pipeline/job/identity.py", "else copy.deepcopy(given)", "else given", tuple(STORE)),
    Mutation("interpolation in the launcher's plain data not resolved", "store: run identity",
             "pipeline/job/identity.py", 'return isinstance(node, str) and "${" in node',
             "return False", tuple(STORE)),
    Mutation("the sweep's common overrides dropped", "launcher: self-check",
             "pipeline/launch/launcher.py",
             '            if (is_structural(key, self.is_group) or key.startswith("hydra.")\n'
             "                    or override in self.common):",
             "            if override in self.common:\n                continue\n"
             '            if (is_structural(key, self.is_group) or key.startswith("hydra.")):',
             ("tests/test_launcher.py::test_reused_configs_equal_hydras_composition_for_every_job",)),
    # the cluster (tests/test_slurm.py, on a real single-node Slurm)
    Mutation("a task's chunk one job short", "cluster: same results",
             "pipeline/launch/launcher.py",
             "chunks = [list(range(start, min(start + self.jobs_per_task, n_jobs)))\n"
             "                  for start in range(0, n_jobs, self.jobs_per_task)]\n"
             "        executor",
             "chunks = [list(range(start, min(start + self.jobs_per_task - 1, n_jobs)))\n"
             "                  for start in range(0, n_jobs, self.jobs_per_task)]\n"
             "        executor", (SLURM + "a_sweep_on_slurm_equals_the_local_launchers",)),
    Mutation("jobs without a result not reported", "cluster: lost tasks",
             "pipeline/launch/jobs.py", "        if failed or missing:", "        if failed:",
             (SLURM + "a_task_cancelled_while_it_runs_leaves_nothing_half_written",)),
    Mutation("the optimiser's task pickled from __main__", "cluster: optimiser",
             "pipeline/optimise.py", "    importable.command_line()", "    command_line()",
             (SLURM + "the_optimiser_on_slurm_resumes_after_its_driver_is_killed",)),
    Mutation("partition not checked", "cluster: bad sbatch option", "pipeline/launch/cli.py",
             "if partition is not None and str(partition) not in partitions:",
             "if partition is not None and not partitions:",
             (SLURM + "a_bad_slurm_setting_is_one_line_before_any_job",)),
    Mutation("sbatch's refusal as a traceback", "cluster: bad sbatch option",
             "pipeline/launch/launcher.py",
             "        except (submitit.core.utils.FailedSubmissionError,\n"
             "                submitit.core.utils.FailedJobError) as err:",
             "        except submitit.core.utils.FailedSubmissionError as err:",
             (SLURM + "a_bad_slurm_setting_is_one_line_before_any_job",)),
]


def scratch_copy() -> Path:
    """A scratch copy of the tracked files (with the working tree's contents)."""
    target = Path(tempfile.mkdtemp(prefix="lsd-mutations-"))
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    for name in files:
        (target / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, target / name)
    return target


def run_one(mutation: Mutation) -> dict:
    """Apply ``mutation`` in its own scratch copy, run its tests, return what failed."""
    copy = scratch_copy()
    try:
        path = copy / mutation.path
        text = path.read_text()
        count = text.count(mutation.old)
        if count != 1:
            return {**mutation._asdict(), "caught_by": [], "error": f"snippet found {count}x"}
        path.write_text(text.replace(mutation.old, mutation.new))
        env = {**os.environ, "PYTHONPATH": str(copy), "NUMBA_CACHE_DIR": str(copy / ".numba")}
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                               "-o", "addopts=", "-rf", *mutation.tests], cwd=copy, env=env,
                              capture_output=True, text=True, timeout=1800)
        failed = sorted(set(re.findall(r"^FAILED (\S+?)(?: - |$)", done.stdout, re.M)))
        errors = re.findall(r"^ERROR (\S+)", done.stdout, re.M)
        return {**mutation._asdict(), "caught_by": failed + errors, "error": "",
                "seconds": round(time.perf_counter() - start, 1)}
    finally:
        shutil.rmtree(copy, ignore_errors=True)


def report(results: list[dict]) -> str:
    lines = ["| mutation | breaks | file | caught by |", "| --- | --- | --- | --- |"]
    for r in results:
        caught = r["error"] or (", ".join(t.split("/")[-1] for t in r["caught_by"][:4])
                                + (f" (+{len(r['caught_by']) - 4} more)"
                                   if len(r["caught_by"]) > 4 else "")) or "**NOTHING**"
        lines.append(f"| {r['name']} | {r['equation']} | {r['path']} | {caught} |")
    missed = [r["name"] for r in results if not r["caught_by"]]
    lines.append(f"\n{len(results) - len(missed)} of {len(results)} mutations caught"
                 + (f"; missed: {', '.join(missed)}" if missed else ""))
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", help="run only these mutations (by name)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=ROOT / "outputs" / "mutations")
    args = parser.parse_args()
    chosen = [m for m in MUTATIONS if not args.only or m.name in args.only]
    with ThreadPoolExecutor(args.jobs) as pool:
        results = list(pool.map(run_one, chosen))
    text = report(results)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "report.md").write_text(text + "\n")
    (args.out / "report.json").write_text(json.dumps(results, indent=1) + "\n")
    print(text)
    sys.exit(1 if any(not r["caught_by"] for r in results) else 0)


if __name__ == "__main__":
    main()
