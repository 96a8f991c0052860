"""Calibrate a small, named set of physical parameters to target skid pan limits.

``python -m pipeline.calibrate [--param KEY:LO:HI ...] [--targets CSV] [--write] [OVERRIDE ...]``

The targets (lateral acceleration limit per differential) are read from a CSV, by default
the paper's skid pan limits in ``pipeline/reference/paper_skidpan.csv``; they are inputs of the
fit, never outputs. Each residual is a simulated skid pan limit minus its target, solved with
``scipy.optimize.least_squares`` (bounded trust region). The fitted values are rounded to the
precision written to the config, simulated again, and stored with their residuals in
``--out`` (``calibration.json`` and ``evaluations.parquet``). The config change is printed as a
unified diff; ``--write`` applies it to the option files in ``conf/`` (review it with
``git diff``): nothing is overwritten silently.
"""

from __future__ import annotations

import argparse
import csv
import difflib
import json
import re
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf
from scipy.optimize import least_squares

from pipeline import storage
from pipeline.build import CONF_DIR, build_inputs, compose_config

REFERENCE = Path(__file__).resolve().parent / "reference" / "paper_skidpan.csv"
#: Default fitted parameters: the tyre's lateral friction scaling (grip level, which sets the
#: locked limit) and the front share of the roll stiffness (front lateral load transfer, which
#: sets when the open differential's inner front tyre runs out of traction).
DEFAULT_PARAMS = ("tyre.scaling.LMUY:1.2:2.0", "vehicle.roll_stiffness_front_fraction:0.25:0.75")
DIGITS = 3  # decimals written to the config


@dataclass(frozen=True)
class Parameter:
    key: str
    lower: float
    upper: float

    @classmethod
    def parse(cls, text: str) -> Parameter:
        """``KEY:LO:HI`` -> Parameter; one clear line if malformed."""
        try:
            key, lower, upper = text.rsplit(":", 2)
            param = cls(key, float(lower), float(upper))
        except ValueError:
            raise ValueError(f"--param={text}: must be KEY:LO:HI with numbers LO < HI") from None
        if not param.lower < param.upper:
            raise ValueError(f"--param={text}: must be KEY:LO:HI with numbers LO < HI")
        return param


@dataclass(frozen=True)
class Calibration:
    keys: list[str]
    start: list[float]
    fitted: list[float]
    targets: dict[str, float]
    limits_mps2: dict[str, float]
    residuals_mps2: dict[str, float]
    evaluations: int  # parameter sets simulated (finite-difference steps and the final check)
    optimizer_status: str


def read_targets(path: Path) -> dict[str, float]:
    """``diff -> lateral_acceleration_limit_mps2`` from a CSV (``#`` lines are comments)."""
    with open(path, newline="") as handle:
        rows = csv.DictReader(line for line in handle if not line.startswith("#"))
        return {row["diff"]: float(row["lateral_acceleration_limit_mps2"]) for row in rows}


def skidpan_limit_mps2(base: DictConfig, values: dict[str, float]) -> float:
    """The simulated skid pan limit of ``base`` with ``values`` set.

    A failed run (no limit to fit) is a ValueError naming the values and the reason.
    """
    cfg = base.copy()
    for key, value in values.items():
        OmegaConf.update(cfg, key, float(value), merge=False)
    summary = build_inputs(cfg).simulate().summary
    if summary.status != "ok":
        raise ValueError(f"skid pan ({cfg.diff.kind}) failed at {values}: {summary.error}; "
                         "narrow the --param bounds")
    return summary.lateral_acceleration_limit_mps2


def calibrate(params: list[Parameter], targets: dict[str, float],
              overrides: tuple[str, ...] = ()) -> tuple[Calibration, list[dict]]:
    """Fit ``params`` so each differential's skid pan limit meets its target."""
    bases = {diff: compose_config("manoeuvre=skidpan", f"diff={diff}", *overrides)
             for diff in targets}
    keys = [p.key for p in params]
    start = []
    for key in keys:
        value = OmegaConf.select(next(iter(bases.values())), key)
        if not isinstance(value, int | float) or isinstance(value, bool):
            raise ValueError(f"--param {key}: not a number in the composed config ({value!r}); "
                             f"set a start value, e.g. with the override +{key}=1.0")
        start.append(float(value))
    for p, x in zip(params, start, strict=True):
        if not p.lower <= x <= p.upper:
            raise ValueError(f"{p.key}={x}: the start value must be between {p.lower} and "
                             f"{p.upper} (--param)")
    rows: list[dict] = []

    def limits(x: np.ndarray) -> dict[str, float]:
        values = dict(zip(keys, x, strict=True))
        out = {}
        for diff, base in bases.items():
            out[diff] = skidpan_limit_mps2(base, values)
            rows.append({"evaluation": len(rows) // len(bases), "diff": diff, **values,
                         "lateral_acceleration_limit_mps2": out[diff]})
        return out

    def residuals(x: np.ndarray) -> np.ndarray:
        got = limits(x)
        return np.array([got[d] - targets[d] for d in targets])

    fit = least_squares(residuals, np.array(start), bounds=([p.lower for p in params],
                                                           [p.upper for p in params]),
                        diff_step=1e-2, x_scale=[p.upper - p.lower for p in params],
                        xtol=1e-4, ftol=1e-4)
    fitted = [round(float(x), DIGITS) for x in fit.x]
    final = limits(np.array(fitted))
    return Calibration(keys=keys, start=start, fitted=fitted, targets=targets,
                       limits_mps2=final,
                       residuals_mps2={d: final[d] - targets[d] for d in targets},
                       evaluations=len(rows) // len(bases), optimizer_status=fit.message), rows


def option_file(cfg: DictConfig, key: str) -> Path:
    """The option YAML in ``conf/`` that sets ``key`` (e.g. tyre.* -> conf/tyre/slick.yaml)."""
    group = key.split(".")[0]
    return CONF_DIR / group / f"{cfg.hydra.runtime.choices[group]}.yaml"


def edited_text(text: str, key: str, value: float, path: Path) -> str:
    """``text`` with the value of ``key``'s last component replaced; comments are kept."""
    name = key.rsplit(".", 1)[-1]
    pattern = re.compile(rf"^([ \t]*{re.escape(name)}:[ \t]*)([^\s#]+)([ \t]*)(.*)$",
                         re.MULTILINE)
    matches = pattern.findall(text)
    if len(matches) != 1:
        raise ValueError(f"{key}: expected one '{name}:' line in {path}, found {len(matches)}")

    def replace(m: re.Match) -> str:  # keep the comment's column where the value fits
        new = f"{value:.{DIGITS}f}"
        gap = len(m.group(2)) + len(m.group(3)) - len(new) if m.group(4) else 0
        return f"{m.group(1)}{new}{' ' * max(gap, 1 if m.group(4) else 0)}{m.group(4)}"

    return pattern.sub(replace, text)


def config_diff(calibration: Calibration, write: bool) -> str:
    """The unified diff of the fitted values into conf/; applied only with ``write``."""
    cfg = compose_config(return_hydra_config=True)
    new_texts: dict[Path, str] = {}
    for key, value in zip(calibration.keys, calibration.fitted, strict=True):
        path = option_file(cfg, key)
        text = new_texts.get(path, path.read_text())
        new_texts[path] = edited_text(text, key, value, path)
    diff = []
    for path, text in new_texts.items():
        old = path.read_text()
        rel = path.relative_to(CONF_DIR.parent)
        diff += difflib.unified_diff(old.splitlines(True), text.splitlines(True),
                                     f"a/{rel}", f"b/{rel}")
        if write:
            storage.write_atomic(path, lambda tmp, text=text: Path(tmp).write_text(text))
    return "".join(diff)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("overrides", nargs="*", help="config overrides, e.g. vehicle.mass_kg=1200")
    parser.add_argument("--param", action="append", default=None,
                        help="KEY:LO:HI to fit (repeat); default "
                             + " ".join(DEFAULT_PARAMS))
    parser.add_argument("--targets", type=Path, default=REFERENCE,
                        help="CSV with diff,lateral_acceleration_limit_mps2")
    parser.add_argument("--out", type=Path, default=Path("outputs/calibration"))
    parser.add_argument("--write", action="store_true",
                        help="apply the printed diff to conf/ (review it with git diff)")
    args = parser.parse_args(argv)
    try:
        params = [Parameter.parse(p) for p in (args.param or DEFAULT_PARAMS)]
        calibration, rows = calibrate(params, read_targets(args.targets),
                                      tuple(args.overrides))
    except ValueError as err:
        sys.exit(f"error: {err}")
    args.out.mkdir(parents=True, exist_ok=True)
    storage.write_table(storage.table_from_rows(rows), args.out / "evaluations.parquet")
    storage.write_json(asdict(calibration), args.out / "calibration.json")
    for key, x0, x in zip(calibration.keys, calibration.start, calibration.fitted, strict=True):
        print(f"{key}: {x0:g} -> {x:.{DIGITS}f}")
    for diff, target in calibration.targets.items():
        print(f"skid pan limit {diff}: {calibration.limits_mps2[diff]:.3f} m/s^2 "
              f"(target {target:.3f}, residual {calibration.residuals_mps2[diff]:+.3f})")
    print(f"{calibration.evaluations} evaluations: {calibration.optimizer_status}")
    print(json.dumps({"stored": str(args.out / "calibration.json")}))
    print(config_diff(calibration, args.write) or "config already at the fitted values")


if __name__ == "__main__":
    main()
