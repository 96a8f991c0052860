# Locked differential (spool): both front wheels turn at one speed, enforced exactly.
kind: locked
