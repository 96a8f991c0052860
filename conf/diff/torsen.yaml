# Helical-gear torque-sensing differential (Quaife ATB type), lsd_core/differentials/torsen.py.
# Torque bias ratios of the Quaife ATB with the common 31 degree helix, measured by Getrag Ford
# on the Focus RS unit (Quaife, quoted on focaljet.com "Torsen vs. Quaife - bias ratio"):
kind: torsen
torque_bias_ratio_drive: 2.1   # T_high / T_low on the throttle
torque_bias_ratio_coast: 1.9   # and off it (less friction on the coast flanks)
preload_torque_nm: 0.0         # the ATB has no preload springs
