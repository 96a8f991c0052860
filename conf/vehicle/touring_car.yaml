# Front-wheel-drive saloon racing car of the touring-car class ([PAPER] Sec. 3: parameters
# not published). Plausible values, each with its reason; the reproduction issue sources and
# calibrates them.
mass_kg: 1150.0                        # with driver: 2.0 L FWD touring car, ~1070 kg + 80 kg driver
weight_distribution_front: 0.60        # FWD saloon with transverse engine ahead of the front axle
wheelbase_m: 2.65                      # mid-size saloon (Ford Mondeo / Honda Accord class)
track_front_m: 1.60                    # widened racing track within touring-car bodywork
track_rear_m: 1.58                     # slightly narrower rear, typical of the class
cg_height_m: 0.45                      # lowered race car, dry sump, driver low and central
yaw_inertia_kgm2: 1700.0               # m k^2 with a yaw radius of gyration k = 1.2 m
roll_inertia_kgm2: 400.0               # sprung body about its CG; roll gyration radius ~0.6 m
unsprung_mass_front_kg: 90.0           # front axle: wheels, uprights, brakes, half shafts
unsprung_mass_rear_kg: 70.0            # rear axle: wheels, uprights, brakes
roll_stiffness_nmprad: 250000.0        # ~0.8 deg/g roll gradient, stiff racing springs and bars
roll_stiffness_front_fraction: 0.5     # balanced; FWD racers move stiffness rearwards to rotate
roll_damping_nmsprad: 11000.0          # ~0.5 of critical roll damping for this inertia
roll_centre_height_front_m: 0.05       # low front roll centre of a lowered MacPherson strut
roll_centre_height_rear_m: 0.10        # slightly higher rear roll centre (twist beam / multi-link)
air_density_kgpm3: 1.2                 # ISA sea level, 20 degC
drag_area_m2: 0.70                     # Cd 0.35 x 2.0 m^2 frontal area with splitter and wing
lift_area_m2: 0.30                     # modest downforce of touring-car aero (-Cl A)
downforce_front_fraction: 0.45         # splitter vs rear wing balance
wheel_inertia_kgm2: 1.0                # 18 in wheel, slick, disc and hub about the spin axis
rolling_resistance_coefficient: 0.012  # racing slick on asphalt
engine_speed_rpm: [1000.0, 3000.0, 5000.0, 6500.0, 7500.0, 8500.0]        # table speeds
engine_full_load_torque_nm: [150.0, 230.0, 265.0, 270.0, 255.0, 225.0]    # 2.0 L NA, ~200 kW at 7500 rpm
engine_coast_torque_nm: [-20.0, -25.0, -32.0, -38.0, -43.0, -48.0]        # motoring (engine braking) torque
engine_inertia_kgm2: 0.15              # crank, light flywheel and clutch of a racing engine
gear_ratios: [2.6, 2.0, 1.65, 1.40, 1.22, 1.08]  # close-ratio sequential six-speed
final_drive_ratio: 4.2                 # 15 m/s in 1st at 5200 rpm, 27.5-28 m/s in 2nd at 7400 rpm
driveline_efficiency: 0.95             # gearbox and differential losses
load_transfer_time_constant_s: 0.02    # pitch/heave response the model leaves out (see vehicle.py)
