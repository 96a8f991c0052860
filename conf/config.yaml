# Defaults list of a study run: one option per group.
defaults:
  - tyre: slick
  - diff: plate
  - _self_
