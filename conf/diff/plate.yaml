# Plate (Salisbury) LSD, paper Eqs. 1-3. Motorsport values, each with its reasoning
# (docs/reproduction.md: how the study's values were chosen).
kind: plate
ramp_angle_drive_deg: 45.0    # common drive ramp of racing plate diffs (30-60 deg offered)
ramp_angle_coast_deg: 60.0    # steeper coast ramp: less locking off throttle, typical choice
ramp_friction: 0.1            # mu_r, lubricated steel crosspin on ramp
ramp_radius_m: 0.045          # R_r, crosspin contact radius of a ~150 mm diff case
friction_faces: 6             # Z_f, two packs of 3 faces; gives a drive locking ratio ~0.4
plate_outer_radius_m: 0.05    # R_o of the clutch plates
plate_inner_radius_m: 0.035   # R_i of the clutch plates
preload_n: 1000.0             # F_p, Belleville preload; ~23 N m preload locking torque
housing_friction: 0.05        # A_p, bearing/side-gear/pinion friction per N m input
c_mu1: 0.03                   # C_mu1, rise of wet-clutch friction with slip speed
c_mu2_per_rpm: 0.05           # C_mu2 (1/rpm), most of the rise within ~40 rpm
c_mu3: 0.09                   # C_mu3, static friction of sintered plates in diff oil
