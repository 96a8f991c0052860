# Viscous combined plate (VCP), paper Eqs. 5-6: the plate diff above with the VC above
# coupled between its outputs.
defaults:
  - plate
  - vc
  - _self_
kind: vcp
