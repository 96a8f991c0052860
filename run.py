"""Hydra entry point: compose the configuration, build the lsd_core objects, report them.

Until the vehicle simulation exists this builds the tyre and differential of the composed
configuration and prints their key characteristics, e.g. ``python run.py diff=vcp``.
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

from pipeline.build import differential_from_config, tyre_from_config


@hydra.main(config_path="conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    tyre = tyre_from_config(cfg.tyre)
    diff = differential_from_config(cfg.diff)
    fz = tyre.coefficients.FNOMIN
    mu_x, mu_y = tyre.peak_friction(fz)
    print(f"tyre {tyre.source}: at Fz={fz:.0f} N peak mu_x={mu_x:.3f} mu_y={mu_y:.3f}, "
          f"peak slip ratio {tyre.peak_slip_ratio(fz):.3f}")
    for t_d in (-500.0, 0.0, 500.0):
        print(f"diff {diff.kind}: T_lock(T_d={t_d:+.0f} N m, omega_d=5 rad/s) = "
              f"{diff.locking_torque_nm(t_d, 5.0):.1f} N m")


if __name__ == "__main__":
    main()
