# Racing slick: the Roborace DevBot MF 5.2 tyre (tir/TUMFTM_OCD_DevBot_MF52.tir; TUM FTM
# Open-Car-Dynamics, Apache-2.0) with its friction scaled to a slick's: the fitted shape,
# stiffness and load sensitivity are kept, only the peak friction changes.
# [CAL] marks the value fitted by `python -m pipeline.calibrate` to the skid pan limits.
tir_file: tir/TUMFTM_OCD_DevBot_MF52.tir   # relative to this directory
scaling:
  LMUX: 1.15   # PDX1 = 1.5 -> peak mu_x 1.73 at FNOMIN (3 kN), ~1.7 at the car's 3.4 kN
  LMUY: 1.505  # [CAL]; PDY1 = 1.2 -> peak mu_y 1.81 at FNOMIN: a dry racing slick
