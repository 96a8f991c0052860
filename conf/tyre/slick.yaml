# Racing slick: the Roborace DevBot MF 5.2 tyre (tir/TUMFTM_OCD_DevBot_MF52.tir; TUM FTM
# Open-Car-Dynamics, Apache-2.0) with its friction scaled to a slick's: the fitted shape,
# stiffness and load sensitivity are kept, only the peak friction changes.
tir_file: tir/TUMFTM_OCD_DevBot_MF52.tir   # relative to this directory
scaling:
  LMUX: 1.0667  # PDX1 = 1.5 -> peak mu_x 1.60 at FNOMIN, a dry racing slick
  LMUY: 1.3333  # PDY1 = 1.2 -> peak mu_y 1.60 at FNOMIN, a dry racing slick
