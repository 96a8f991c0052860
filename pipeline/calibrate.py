"""Calibrate a small, named set of physical parameters: system identification on named targets.

``python -m pipeline.calibrate [--param KEY:LO:HI ...] [--targets CSV ...] [--train SET ...]
[--write] [OVERRIDE ...]``

The targets are read from CSVs, by default the paper's skid pan limits
(``pipeline/reference/paper_skidpan.csv``) and Table 1 (``paper_table1.csv``); they are inputs
of the fit, never outputs. ``--train`` names the training set (default: the skid pan limits and
Table 1's 28 m/s row: ``skidpan corner@28``); every other target is held out, simulated with
the fitted values and reported separately. Each training residual is (simulated - target) /
tolerance, the acceptance band of the target's kind (:data:`TOLERANCES`), solved with
``scipy.optimize.least_squares`` (bounded trust region). The fitted values are rounded to the
precision written to the config, simulated again, and stored with every evaluation in ``--out``
(``calibration.json`` and ``evaluations.parquet``). The config change is printed as a unified
diff; ``--write`` applies it to the option files in ``conf/`` (review it with ``git diff``):
nothing is overwritten silently.
"""

from __future__ import annotations

import argparse
import csv
import difflib
import json
import math
import re
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf
from scipy.optimize import least_squares

from pipeline.build import CONF_DIR, build_inputs, compose_config
from pipeline.job import storage
from pipeline.job.row import Status

REFERENCE_DIR = Path(__file__).resolve().parent / "reference"
REFERENCE = REFERENCE_DIR / "paper_skidpan.csv"
REFERENCES = (REFERENCE, REFERENCE_DIR / "paper_table1.csv")
#: Default training set: the skid pan targets (limits, plate and VCP lock points) and Table 1's
#: 28 m/s row.
DEFAULT_TRAIN = ("skidpan", "corner@28")
#: The priors of the default fitted parameters: the range each may take, with its source or
#: reasoning. A fit stays inside them (they are its bounds) and names a value that ends at one.
#: Only physical parameters of the paper's model (its car and tyre) are fitted.
PRIORS = {
    # grip level: peak mu_y = PDY1 LMUY = 1.2 LMUY at the file's 3 kN. A dry racing slick's
    # peak friction is 1.5-1.9: touring and GT slicks on heavier cars at the low end, 1.85 for
    # the Formula One front tyre of TUM's lap time simulation (laptime-simulation, F1 car
    # parameters, muy at fz_0 = 3 kN)
    "tyre.scaling.LMUY": (1.25, 1.55,
                          "peak mu_y 1.50-1.86 at 3 kN: a dry racing slick"),
    # front share of the elastic roll stiffness: a front-drive racing saloon runs a stiff rear
    # (a rear bar, or stiff rear springs) so the car turns and the inner front keeps its load
    # for traction; its share is below its front weight share (0.60). Below 0.35 the rear
    # would carry two thirds of the transfer, beyond what an S2000 touring car's MacPherson
    # rear runs with its rear bar at its stiffest
    "vehicle.roll_stiffness_front_fraction": (0.35, 0.60,
                                              "front-drive practice: a stiff rear, the "
                                              "front share below the 0.60 front weight share"),
}
DEFAULT_PARAMS = tuple(f"{key}:{low}:{high}" for key, (low, high, _) in PRIORS.items())
DIGITS = 3  # decimals written to the config
#: Residual scale of each metric: the acceptance band of a reproduced cell (Table 1 within
#: 0.010 s and 0.15 m/s^2, skid pan limits within 0.1 m/s^2).
TOLERANCES = {"manoeuvre_time_s": 0.010, "peak_lateral_acceleration_mps2": 0.15,
              "lateral_acceleration_limit_mps2": 0.1,
              # the paper's "about 12 m/s^2": a figure read, not a number stated
              "lock_lateral_acceleration_mps2": 1.0}


@dataclass(frozen=True)
class Parameter:
    key: str
    lower: float
    upper: float

    @classmethod
    def parse(cls, text: str) -> Parameter:
        """``KEY:LO:HI`` -> Parameter; one clear line if malformed, or if the bounds of a
        parameter with a prior (:data:`PRIORS`) leave it."""
        try:
            key, lower, upper = text.rsplit(":", 2)
            param = cls(key, float(lower), float(upper))
        except ValueError:
            raise ValueError(f"--param={text}: must be KEY:LO:HI with numbers LO < HI") from None
        if not param.lower < param.upper:
            raise ValueError(f"--param={text}: must be KEY:LO:HI with numbers LO < HI")
        if key in PRIORS:
            low, high, reason = PRIORS[key]
            if not low <= param.lower < param.upper <= high:
                raise ValueError(f"--param={text}: the bounds must lie within the prior of "
                                 f"{key}, {low:g} to {high:g} ({reason})")
        return param

    def bound_reached(self, value: float) -> str:
        """'lower' or 'upper' if ``value`` sits at that bound (within 0.5 % of the range, or
        within the config's rounding), else ''."""
        tolerance = max(0.005 * (self.upper - self.lower), 10.0**-DIGITS)
        if value - self.lower <= tolerance:
            return "lower"
        if self.upper - value <= tolerance:
            return "upper"
        return ""


@dataclass(frozen=True)
class Target:
    """One number to reproduce: a summary ``metric`` of one run (manoeuvre, diff, speed)."""

    manoeuvre: str
    diff: str
    speed_mps: float  # NaN for the skid pan
    metric: str
    value: float

    @property
    def run(self) -> tuple[str, ...]:
        """The overrides of the run that gives this number."""
        speed = () if math.isnan(self.speed_mps) else (f"manoeuvre.speed_mps={self.speed_mps}",)
        return (f"manoeuvre={self.manoeuvre}", f"diff={self.diff}", *speed)

    @property
    def label(self) -> str:
        speed = "" if math.isnan(self.speed_mps) else f" {self.speed_mps:g} m/s"
        return f"{self.manoeuvre}{speed} {self.diff} {self.metric}"

    def in_set(self, spec: str) -> bool:
        """Whether this target is in a ``--train`` set (``MANOEUVRE`` or ``MANOEUVRE@SPEED``)."""
        manoeuvre, _, speed = spec.partition("@")
        return manoeuvre == self.manoeuvre and (not speed or float(speed) == self.speed_mps)


@dataclass(frozen=True)
class Calibration:
    keys: list[str]
    start: list[float]
    fitted: list[float]
    training: list[dict]  # label, target, simulated, residual, tolerance, within
    held_out: list[dict]
    evaluations: int  # parameter sets simulated (finite-difference steps and the final check)
    optimizer_status: str
    at_bound: dict[str, str]  # key -> 'lower' or 'upper' for a fitted value at a bound


def read_targets(path: Path) -> list[Target]:
    """The targets of a CSV (``#`` lines are comments): skid pan numbers (``diff,<metric>...``,
    e.g. ``lateral_acceleration_limit_mps2``; an empty cell is no target) or a Table 1
    (``metric,speed_mps,<diff>...``, corner)."""
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(line for line in handle if not line.startswith("#")))
    columns = set(rows[0]) if rows else set()
    if "diff" in columns and columns - {"diff"} <= set(TOLERANCES) and len(columns) > 1:
        return [Target("skidpan", row["diff"], math.nan, metric, float(value))
                for row in rows for metric, value in row.items()
                if metric != "diff" and value not in ("", None)]
    if {"metric", "speed_mps"} <= columns:
        return [Target("corner", diff, float(row["speed_mps"]), row["metric"], float(value))
                for row in rows for diff, value in row.items()
                if diff not in ("metric", "speed_mps")]
    raise ValueError(f"--targets {path}: needs the columns diff,<skid pan metric>... (of "
                     f"{', '.join(TOLERANCES)}) or metric,speed_mps,<diff>...")


def simulated_summary(base: DictConfig, values: dict[str, float]) -> dict[str, float]:
    """The summary numbers of the run ``base`` with ``values`` set.

    A failed run (nothing to fit) is a ValueError naming the run, the values and the reason.
    """
    cfg = base.copy()
    for key, value in values.items():
        OmegaConf.update(cfg, key, float(value), merge=False)
    summary = build_inputs(cfg).simulate().summary
    if summary.status != Status.OK:
        raise ValueError(f"{cfg.manoeuvre.kind} ({cfg.diff.kind}) failed at {values}: "
                         f"{summary.error}; narrow the --param bounds")
    return asdict(summary)


def calibrate(params: list[Parameter], targets: list[Target], train: tuple[str, ...],
              overrides: tuple[str, ...] = ()) -> tuple[Calibration, list[dict]]:
    """Fit ``params`` to the targets in the ``train`` sets; report the others as held out."""
    training = [t for t in targets if any(t.in_set(spec) for spec in train)]
    if not training:
        raise ValueError(f"--train {' '.join(train)}: selects none of the targets")
    bases = {t.run: compose_config(*t.run, *overrides) for t in targets}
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

    def simulate(x, chosen: list[Target]) -> list[dict]:
        values = dict(zip(keys, x, strict=True))
        runs = {t.run: simulated_summary(bases[t.run], values) for t in chosen}
        evaluation = 1 + max((r["evaluation"] for r in rows), default=-1)
        out = []
        for t in chosen:
            got = runs[t.run][t.metric]
            residual = got - t.value
            out.append({"label": t.label, "target": t.value, "simulated": got,
                        "residual": residual, "tolerance": TOLERANCES[t.metric],
                        "within": abs(residual) <= TOLERANCES[t.metric]})
            rows.append({"evaluation": evaluation, "target": t.label, **values,
                         "simulated": got})
        return out

    fit = least_squares(
        lambda x: np.array([r["residual"] / r["tolerance"] for r in simulate(x, training)]),
        np.array(start), bounds=([p.lower for p in params], [p.upper for p in params]),
        diff_step=1e-2, x_scale=[p.upper - p.lower for p in params], xtol=1e-4, ftol=1e-4)
    fitted = [round(float(x), DIGITS) for x in fit.x]
    held_out = [t for t in targets if t not in training]
    final = simulate(fitted, training + held_out)  # the rounded values, every target
    at_bound = {p.key: bound for p, x in zip(params, fitted, strict=True)
                if (bound := p.bound_reached(x))}
    return Calibration(keys=keys, start=start, fitted=fitted, training=final[:len(training)],
                       held_out=final[len(training):],
                       evaluations=1 + rows[-1]["evaluation"], optimizer_status=fit.message,
                       at_bound=at_bound), rows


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


def _table(title: str, results: list[dict]) -> str:
    within = sum(r["within"] for r in results)
    lines = [f"{title}: {within} of {len(results)} within tolerance"]
    lines += [f"  {r['label']:58} {r['simulated']:9.3f} (target {r['target']:.3f}, "
              f"{r['residual']:+.3f}{'' if r['within'] else ', outside'})" for r in results]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("overrides", nargs="*", help="config overrides, e.g. vehicle.mass_kg=1200")
    parser.add_argument("--param", action="append", default=None,
                        help="KEY:LO:HI to fit (repeat); default "
                             + " ".join(DEFAULT_PARAMS))
    parser.add_argument("--targets", type=Path, action="append", default=None,
                        help="CSV of skid pan limits or a Table 1 (repeat); default the paper's")
    parser.add_argument("--train", nargs="+", default=list(DEFAULT_TRAIN),
                        help="training sets, MANOEUVRE or MANOEUVRE@SPEED; default "
                             + " ".join(DEFAULT_TRAIN))
    parser.add_argument("--out", type=Path, default=Path("outputs/calibration"))
    parser.add_argument("--write", action="store_true",
                        help="apply the printed diff to conf/ (review it with git diff)")
    args = parser.parse_args(argv)
    try:
        params = [Parameter.parse(p) for p in (args.param or DEFAULT_PARAMS)]
        targets = [t for path in (args.targets or REFERENCES) for t in read_targets(path)]
        calibration, rows = calibrate(params, targets, tuple(args.train),
                                      tuple(args.overrides))
    except ValueError as err:
        sys.exit(f"error: {err}")
    args.out.mkdir(parents=True, exist_ok=True)
    storage.write_table(storage.table_from_rows(rows), args.out / "evaluations.parquet")
    storage.write_json(asdict(calibration), args.out / "calibration.json")
    for key, x0, x in zip(calibration.keys, calibration.start, calibration.fitted, strict=True):
        bound = calibration.at_bound.get(key)
        print(f"{key}: {x0:g} -> {x:.{DIGITS}f}" + (f" (at its {bound} bound)" if bound else ""))
    print(_table("training set", calibration.training))
    if calibration.held_out:
        print(_table("held out", calibration.held_out))
    print(f"{calibration.evaluations} evaluations: {calibration.optimizer_status}")
    print(json.dumps({"stored": str(args.out / "calibration.json")}))
    print(config_diff(calibration, args.write) or "config already at the fitted values")


if __name__ == "__main__":
    main()
