# Viscous coupling across an open differential, paper Eq. 4 with a shear-thinning (Cross)
# silicone fluid at 25 degC. Placeholder values, each reasoned; calibrated in the
# reproduction issue.
kind: vc
vc_shear_faces: 30                     # Z_f, shear faces of a compact axle VC
vc_outer_radius_m: 0.06                # R_o of the plates
vc_inner_radius_m: 0.04                # R_i of the plates
vc_gap_m: 0.0003                       # s, plate spacing of 0.3 mm
vc_geometry_factor: 0.7                # K_g, area lost to slots and perforations
vc_density_kgpm3: 970.0                # rho of polydimethylsiloxane (silicone) fluid
vc_viscosity_zero_shear_mm2ps: 10000.0 # nu_0, a 10,000 cSt coupling fluid
vc_critical_shear_rate_1ps: 700.0      # Cross onset of shear thinning for that grade
vc_shear_thinning_exponent: 0.6        # Cross exponent m (power-law index 1 - m = 0.4)
