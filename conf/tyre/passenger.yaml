# Road tyre: the 205/60R15 passenger-car tyre of Pacejka, *Tire and Vehicle Dynamics* (2006),
# Table A3.1, MF 6.1 (tir/Pacejka2006_205_60R15_MF61.tir, CC-BY-SA-4.0), as fitted: no friction
# or stiffness scaling (a road tyre on dry asphalt; its peak mu_x is 1.21 and mu_y 0.99 at its
# 4 kN nominal load, PDX1 and |PDY1|). With it the touring car holds the 15 m/s corner and not
# the on-limit speeds a racing slick holds.
tir_file: tir/Pacejka2006_205_60R15_MF61.tir   # relative to this directory
scaling: {}   # the file's own friction and stiffness (its LMUX = LMUY = 1)
# The table gives no longitudinal relaxation coefficients (PTX1-3 = 0), which the simulation
# needs. Estimate: the DevBot fit's normalised length at nominal load (sigma_kappa = PTX1 R0 at
# FNOMIN: 0.235 m here), its small load terms dropped; a road tyre's softer carcass relaxes over
# a longer length, so this is on the short side.
transient:
  PTX1: 0.75   # as the DevBot fit: sigma_kappa = 0.75 R0 at FNOMIN
  PTX2: 0.0    # no load dependence beyond Fz itself
  PTX3: 0.0    # no exponential load term
