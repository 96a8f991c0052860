# Racing slick of a front-drive touring car: tir/lsd_touring_slick_MF52.tir, derived from the
# Roborace DevBot MF 5.2 fit (TUM FTM Open-Car-Dynamics, Apache-2.0) with a slick's slip
# stiffnesses and their load dependence; each changed coefficient has its reasoning beside it in
# the file. Over 1-5 kN (tests/test_tyre.py): cornering stiffness rising 2.5x (less than the
# load), peak mu_y falling 10 %, side force peak at 4.2-7.8 deg and drive force peak at slip
# ratio 0.108-0.112 (a slick peaks at lower slip than a road tyre's 6-10 deg: Milliken and
# Milliken, *Race Car Vehicle Dynamics*, 1995, Ch. 2).
# [CAL] marks the value fitted by `python -m pipeline.calibrate` inside its prior
# (pipeline/calibrate.py PRIORS).
tir_file: tir/lsd_touring_slick_MF52.tir   # relative to this directory
scaling:
  LMUX: 1.15   # PDX1 = 1.5 -> peak mu_x 1.73 at FNOMIN (3 kN): a dry racing slick
  LMUY: 1.484  # [CAL]; PDY1 = 1.2 -> peak mu_y 1.78 at FNOMIN: a dry racing slick
