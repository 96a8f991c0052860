# Viscous coupling across an open differential, paper Eq. 4 with a shear-thinning (Cross)
# silicone fluid, isothermal at the paper's nominal 25 degC. Estimates for a stiff racing
# coupling that fits inside a transaxle: its torque rises ~6 N m/rpm at small speed
# differences (93 N m at the 15 rpm the 50 m bend imposes at 15 m/s; 127 N m at 25 rpm,
# 267 N m at 100 rpm), above the plate diff's locking at cruise throttle, as the paper's
# 15 m/s results imply (VC and VCP understeer more than the plate diff, [PAPER] Sec. 5).
kind: vc
vc_shear_faces: 40                     # Z_f, 20 inner + 21 outer plates: 40 shearing gaps
vc_outer_radius_m: 0.065               # R_o, plates of 130 mm diameter
vc_inner_radius_m: 0.04                # R_i, inner edge of the slotted outer plates
vc_gap_m: 0.00025                      # s, plate spacing of 0.25 mm (spacer rings)
vc_geometry_factor: 0.7                # K_g, area lost to slots and perforations
vc_density_kgpm3: 970.0                # rho of polydimethylsiloxane (silicone) fluid
vc_viscosity_zero_shear_mm2ps: 60000.0 # nu_0, a 60,000 cSt coupling fluid (stiff coupling)
vc_critical_shear_rate_1ps: 150.0      # Cross onset of shear thinning: lower for thicker grades
vc_shear_thinning_exponent: 0.6        # Cross exponent m (power-law index 1 - m = 0.4)
