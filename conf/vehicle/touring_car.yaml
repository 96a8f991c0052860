# Front-wheel-drive saloon racing car of the FIA Super 2000 touring-car class (2.0 L NA,
# six-speed sequential, MacPherson struts), the class of the paper's vehicle ([PAPER] Sec. 3
# does not publish its parameters). Sources: [S2000] FIA Super 2000 touring-car rules as
# summarised by advan.com (WTCC 2008 technical notes) and honda.co.jp (WTCC 2012 machine
# regulations); [WTCC11] FIA 2011 WTCC base weights (motorsport-magazin.com, advan.com 2011).
# Values without a source are engineering estimates, with the reasoning beside them.
# [CAL] marks the value fitted by `python -m pipeline.calibrate` inside its prior.
mass_kg: 1150.0                        # [WTCC11] FWD 2.0 L NA (Volvo C30 2.0) 1,150 kg with driver
weight_distribution_front: 0.60        # transverse engine and gearbox ahead of the front axle
wheelbase_m: 2.65                      # C/D-segment saloon (SEAT Leon 2.58, Chevrolet Cruze 2.69)
track_front_m: 1.60                    # production ~1.53 m widened by S2000 arches and 9 in rims
track_rear_m: 1.58                     # slightly narrower rear, as on the production cars
cg_height_m: 0.45                      # 80 mm minimum ride height [S2000], engine and driver low
yaw_inertia_kgm2: 1700.0               # m k^2 with yaw radius of gyration k = 1.2 m (0.46 L)
roll_inertia_kgm2: 400.0               # sprung body about its CG; roll radius of gyration ~0.6 m
unsprung_mass_front_kg: 90.0           # 2 x (17 in wheel + slick + upright + brake) + shafts
unsprung_mass_rear_kg: 70.0            # 2 x (wheel + slick + upright + smaller brake)
roll_stiffness_nmprad: 250000.0        # ~0.8 deg/g roll gradient: stiff racing springs and bars
roll_stiffness_front_fraction: 0.414   # [CAL] inside its prior 0.35-0.60 (pipeline/calibrate.py): a stiff rear
roll_damping_nmsprad: 11000.0          # ~0.5 of critical for this roll stiffness and inertia
roll_centre_height_front_m: 0.05       # lowered MacPherson strut: roll centre near the ground
roll_centre_height_rear_m: 0.10        # MacPherson rear [S2000], slightly higher than the front
air_density_kgpm3: 1.2                 # ISA sea level at 20 degC
drag_area_m2: 0.70                     # Cd 0.35 x 2.0 m^2 frontal area with splitter and wing
lift_area_m2: 0.30                     # modest downforce (-Cl A) of homologated S2000 aero
downforce_front_fraction: 0.45         # splitter vs rear wing balance
wheel_inertia_kgm2: 1.0                # 9x17 in rim [S2000], slick, disc and hub (~25 kg)
rolling_resistance_coefficient: 0.012  # racing slick on asphalt
engine_speed_rpm: [1000.0, 3000.0, 5000.0, 6500.0, 7500.0, 8500.0]        # 8,500 rpm limit [S2000]
engine_full_load_torque_nm: [150.0, 230.0, 265.0, 270.0, 255.0, 225.0]    # 2.0 L NA, 200 kW at 7,500 rpm
engine_coast_torque_nm: [-20.0, -25.0, -32.0, -38.0, -43.0, -48.0]        # motoring (engine braking) torque
engine_inertia_kgm2: 0.15              # crank, light flywheel and clutch of a racing engine
gear_ratios: [2.6, 2.0, 1.65, 1.40, 1.22, 1.08]  # six-speed sequential [S2000], close ratios
shift_time_s: 0.05                     # sequential dog-ring gearbox, flat shift with an ignition cut: 30-60 ms in neutral
final_drive_ratio: 4.2                 # 15 m/s in 1st at 5,200 rpm, 27.5-28 m/s in 2nd at 7,400 rpm
driveline_efficiency: 0.95             # gearbox and differential losses
load_transfer_time_constant_s: 0.02    # pitch/heave response the model leaves out (see vehicle.py)
# Brakes (no ABS in the class): enough torque to lock all four wheels at full pedal. The ideal
# balance is the front axle's dynamic share of the load at the car's braking limit,
# (W_f + m d h / L) / W (brakepower.com, "Brake Balance"): 0.60 + 1.7 g x 0.45 / 2.65 = 0.89
# on the slick (lsd_core.speed_profile.brake_limit_mps2 finds its maximum there, 1.7-1.9 g);
# set a little front of it, so the front axle locks first (a locked rear axle spins the car)
brake_torque_max_nm: 7000.0            # four 330-380 mm discs: 3.2 kN m a front wheel, 0.35 a rear
brake_front_share: 0.90                # brake balance: the front axle's share of the torque
