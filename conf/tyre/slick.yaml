# Racing slick: the Roborace DevBot MF 5.2 tyre (tir/TUMFTM_OCD_DevBot_MF52.tir; TUM FTM
# Open-Car-Dynamics, Apache-2.0) with its friction and slip stiffness scaled to a slick's: the
# fitted shapes and load sensitivities are kept; LKX and LKY put the force peaks where a racing
# slick has them (tests/test_tyre.py): drive force at slip ratio 0.08-0.14 and side force at
# 4-8 deg over 1.5-4 kN, most of what the tyres carry in the corner and on the skid pan (a slick
# peaks at lower slip than a road tyre's 6-10 deg: Milliken and Milliken, *Race Car Vehicle
# Dynamics*, 1995, Ch. 2; the DevBot fit as scaled for friction alone peaked at 0.24 and
# 9-15 deg).
# [CAL] marks the value fitted by `python -m pipeline.calibrate` (skid pan limits and Table 1's
# 28 m/s row).
tir_file: tir/TUMFTM_OCD_DevBot_MF52.tir   # relative to this directory
scaling:
  LMUX: 1.15   # PDX1 = 1.5 -> peak mu_x 1.73 at FNOMIN (3 kN), ~1.7 at the car's 3.4 kN
  LKX: 2.5    # longitudinal slip stiffness x2.5: peak kappa 0.14 (1.35 kN) to 0.08 (4 kN)
  LKY: 1.8    # cornering stiffness x1.8: peak alpha 8.1 deg (1.35 kN) to 4.2 deg (4 kN)
  LMUY: 1.467  # [CAL]; PDY1 = 1.2 -> peak mu_y 1.76 at FNOMIN: a dry racing slick
