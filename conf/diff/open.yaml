# Open (bevel-gear) differential: no locking torque, equal torque to both wheels.
kind: open
