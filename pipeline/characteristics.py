"""Differential characteristics as stored results (the report's Figs. 2-4 read them).

``python -m pipeline.characteristics --out DIR [diff.* OVERRIDES]`` composes each ``diff``
option of ``conf/`` (with its schema, as a study's composition has it) and writes into DIR:

- ``locking_tables.parquet``: each model's locking-torque look-up table, the very table the
  simulation interpolates (diff, t_d_nm, omega_d_radps, t_lock_nm); the locked differential
  (a spool, unbounded) has none;
- ``plate_friction.parquet``: mu_p against omega_d (Eq. 3) for the plate models, with their
  critical torques T_dd and T_dc;
- ``vc_viscosity.parquet``: the VC fluid's kinematic viscosity against shear rate;
- ``provenance.json``: the configs and the sha256 of each file.
"""

from __future__ import annotations

import argparse
import sys
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import pyarrow as pa

from lsd_core.differential import Differential
from lsd_core.differentials import KINDS
from pipeline.build import compose_group, differential_from_config, plain
from pipeline.job import storage

SHEAR_RATES_1PS = np.logspace(0.0, 5.0, 101)


def diff_configs(overrides: tuple[str, ...] = ()) -> dict[str, dict]:
    """Each ``diff`` option of ``conf/`` as a study's composition has it, with ``overrides``
    (``diff.*`` keys: a differential's characteristics do not depend on the rest of the car),
    plain."""
    return {kind: plain(compose_group("diff", kind, *overrides)) for kind in KINDS}


def configured_differentials(overrides: tuple[str, ...] = ()) -> dict[str, Differential]:
    """Each ``diff`` option of ``conf/`` built into a :class:`Differential`."""
    return {kind: differential_from_config(cfg) for kind, cfg in diff_configs(overrides).items()}


def characteristics_tables(diffs: dict[str, Differential]) -> dict[str, pa.Table]:
    """The three characteristic tables of the given differentials."""
    locking, friction, viscosity = [], [], []
    for kind, diff in diffs.items():
        table = diff.table()
        if not table.spool:
            t_d, omega = np.meshgrid(table.t_d_nm, table.omega_d_radps, indexing="ij")
            locking.append(pa.table({"diff": [kind] * t_d.size, "t_d_nm": t_d.ravel(),
                                     "omega_d_radps": omega.ravel(),
                                     "t_lock_nm": table.t_lock_nm.ravel()}))
        plate, viscous = getattr(diff, "plate", None), getattr(diff, "viscous", None)
        if plate is not None:  # a model with a plate pack
            omega = table.omega_d_radps
            mu = plate.friction_coefficient(omega)
            t_dd, t_dc = plate.critical_torques_nm(0.0)
            friction.append(pa.table({"diff": [kind] * omega.size, "omega_d_radps": omega,
                                      "mu_p": mu, "t_dd_nm": np.full(omega.size, t_dd),
                                      "t_dc_nm": np.full(omega.size, t_dc)}))
        if viscous is not None:  # a model with a viscous coupling
            nu = viscous.viscosity_m2ps(SHEAR_RATES_1PS)
            viscosity.append(pa.table({"diff": [kind] * nu.size,
                                       "shear_rate_1ps": SHEAR_RATES_1PS,
                                       "viscosity_m2ps": nu}))
    parts = (locking, friction, viscosity)  # in the order of storage.CHARACTERISTICS
    return {name: pa.concat_tables(tables)
            for name, tables in zip(storage.CHARACTERISTICS, parts, strict=True)}


def write_characteristics(out_dir: Path, overrides: tuple[str, ...] = ()) -> list[Path]:
    """Evaluate and store the characteristics of every configured differential."""
    configs = diff_configs(overrides)
    diffs = {kind: differential_from_config(cfg) for kind, cfg in configs.items()}
    written = []
    for name, table in characteristics_tables(diffs).items():
        path = out_dir / name
        storage.write_table(table.replace_schema_metadata(
            {b"units": storage.units_json(table.column_names)}), path)
        written.append(path)
    storage.write_json({"configs": configs, "overrides": list(overrides),
                        "created_utc": datetime.now(UTC).isoformat(),
                        "sha256": {p.name: storage.sha256_file(p) for p in written}},
                       out_dir / storage.PROVENANCE)
    return written


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("outputs/characteristics"))
    parser.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. diff.preload_n=0")
    args = parser.parse_args(argv)
    for override in args.overrides:
        if not override.lstrip("+~").startswith("diff."):
            print(f"error: {override}: the characteristics take diff.* overrides only (a "
                  "differential's do not depend on the rest of the car)", file=sys.stderr)
            sys.exit(2)
    for path in write_characteristics(args.out, tuple(args.overrides)):
        print(path)


if __name__ == "__main__":
    main()
