"""The report's section on a setup optimisation (pipeline.optimise), from its stored study only:
the trade-off fronts, the best setups beside the reference ones, and which parameters matter.

A study folder holds ``trials.parquet`` (one row per trial: ``param.<key>`` columns, one column
per objective, the run ids), ``optuna.db`` and ``references.parquet`` (the setups of
``optimise.references`` on the same manoeuvres, each with its label; by default the paper's
plate, VC and VCP); trial 0 is the configured setup.
"""

from __future__ import annotations

import html
import warnings
from pathlib import Path

import pandas as pd
import yaml

from pipeline.job import storage
from pipeline.report.kit import (
    Section,
    figure_html,
    html_table,
    provenance_cells,
    pyplot,
    save,
    table_cells,
)
from pipeline.results import Study

#: Setups listed beside the configured one: the quickest of the Pareto front.
BEST_SHOWN = 6
#: The objectives drawn first against the study's first one, and the one the points are
#: coloured by, where a study has them (the corner presets' tyre work, skid pan limit and
#: lift-off reaction).
WORK, LIMIT, STABILITY = ("tyre_work_total_j", "lateral_acceleration_limit_mps2",
                          "liftoff_yaw_velocity_ratio")


def load(directory: Path) -> tuple[pd.DataFrame, dict, pd.DataFrame] | None:
    """The trials, the results file and the reference setups (none for a study without
    them) of a study folder, or None if it is not one."""
    if not (directory / storage.TRIALS).is_file():
        return None
    trials = storage.read_table(directory / storage.TRIALS).to_pandas()
    results = yaml.safe_load((directory / storage.RESULTS).read_text())
    references = (storage.read_table(directory / storage.REFERENCES).to_pandas()
                  if (directory / storage.REFERENCES).is_file() else pd.DataFrame())
    return trials, results, references


def reference_labels(references: pd.DataFrame) -> pd.Series:
    """Each reference setup's label (its name in a study stored before labels were)."""
    return references.get("label", references.get("reference", pd.Series(dtype=str)))


def setups_shown(done: pd.DataFrame, front: set[int], references: pd.DataFrame,
                 primary: str) -> pd.DataFrame:
    """The reference setups, the configured one (trial 0) and the best of the Pareto front by
    the ``primary`` objective (the study's first: a time), each labelled; trial 0 is named
    with the reference it equals (same runs) rather than shown twice."""
    run_ids = [c for c in done.columns if c.startswith("run_id.")]
    refs = references.assign(setup=reference_labels(references))
    trial0 = done[done["trial"] == 0]
    if not trial0.empty and not refs.empty:
        same = (refs[run_ids] == trial0[run_ids].iloc[0]).all(axis=1)
        refs.loc[same, "setup"] += ", trial 0"
        if same.any():
            trial0 = trial0.iloc[0:0]
    # trial 0 is shown once, as the configured setup or as the reference it equals
    best = done[done["trial"].isin(front - {0})].sort_values(primary).head(BEST_SHOWN)
    trials = pd.concat([trial0.assign(setup="trial 0 (configured)"),
                        best.assign(setup=[f"trial {n}" for n in best["trial"]])])
    return pd.concat([refs, trials], ignore_index=True)


def runs_rows(trials: pd.DataFrame, references: pd.DataFrame, store_dir: Path | None
              ) -> list[list[str]]:
    """A row per stored run of the study: its setup, manoeuvre and run id, and from the
    store (where the study names it and it is there) the commit and time it was simulated."""
    rows = []
    setups = [*zip(reference_labels(references), (r for _, r in references.iterrows()),
                   strict=True),
              *((f"trial {t['trial']}", t) for _, t in trials.iterrows())]
    for setup, row in setups:
        for column in (c for c in row.index if c.startswith("run_id.")):
            run_id = row[column] if isinstance(row[column], str) else ""
            provenance = (storage.read_provenance(store_dir / run_id)
                          if store_dir and run_id and (store_dir / run_id / storage.PROVENANCE
                                                       ).is_file() else {})
            rows.append([setup, column.removeprefix("run_id."), run_id or "-",
                         *provenance_cells(provenance)])
    return rows


def importances(directory: Path, results: dict) -> pd.DataFrame:
    """Each parameter's importance for each objective, by Optuna's default evaluator
    (PED-ANOVA: how much a parameter decides reaching an objective's best values)."""
    import optuna

    study = optuna.load_study(study_name=results["name"],
                              storage=f"sqlite:///{directory / storage.STUDY_DB}")
    rows = {}
    for k, (metric, direction) in enumerate(zip(results["objectives"], results["directions"],
                                                strict=True)):
        sign = -1.0 if direction == "maximize" else 1.0  # it ranks low values as best
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rows[metric] = optuna.importance.get_param_importances(
                study, target=lambda t, k=k, s=sign: s * t.values[k])
    return pd.DataFrame(rows).fillna(0.0)


def optimise_section(study: Study, directory: Path, out: Path, name: str) -> Section | None:
    """The fronts figure, the best-setups table and the importances of one study folder."""
    loaded = load(directory)
    if loaded is None:
        return None
    trials, results, references = loaded
    done = trials[trials["state"] == "COMPLETE"]
    params = [c for c in trials.columns if c.startswith("param.")]
    front = {t["trial"] for t in results["pareto_front"]}
    plt = pyplot()
    # the first objective (a time) against each other one there is, but the colour's (else
    # against the trial)
    primary, *rest = results["objectives"]
    others = [m for m in (WORK, LIMIT) if m in rest] + [
        m for m in rest if m not in (WORK, LIMIT, STABILITY)] or ["trial"]
    fig, axes = plt.subplots(1, len(others), figsize=(5.5 * len(others) + 0.5, 4.2),
                             squeeze=False, constrained_layout=True)
    colour = done.get(STABILITY)
    on_front = done[done["trial"].isin(front)]
    configured = done[done["trial"] == 0]
    for ax, other in zip(axes[0], others, strict=True):
        shade = {} if colour is None else {"c": colour, "cmap": "viridis_r"}
        points = ax.scatter(done[other], done[primary], s=14, **shade)
        ax.scatter(on_front[other], on_front[primary], facecolors="none", edgecolors="#d62728",
                   s=40, lw=0.9, label="Pareto front (all objectives)")
        ax.scatter(configured[other], configured[primary], marker="*", s=160, color="black",
                   label="configured setup (trial 0)")
        placed = references if other in references else references.iloc[0:0]
        for (_, ref), label, marker in zip(placed.iterrows(), reference_labels(placed),
                                           "DsP^v", strict=False):
            ax.scatter(ref[other], ref[primary], marker=marker, s=46, facecolors="none",
                       edgecolors="black", lw=1.0, label=label)
        ax.set(xlabel=other, ylabel=primary)
        ax.legend(fontsize=7)
    if colour is not None:
        fig.colorbar(points, ax=axes[0].tolist(), label=f"{STABILITY} (lift-off; > 1: tuck-in)")
    fig.suptitle(f"Setup optimisation {results['name']}: {len(done)} trials")
    paths = save(fig, study, out, name)
    shown = setups_shown(done, front, references, primary)
    columns = ["setup", *params, *results["objectives"]]
    # energies to the joule; times, accelerations and ratios to four decimals
    digits = {**dict.fromkeys(params, 1), **{m: 0 if m.endswith("_j") else 4
                                              for m in results["objectives"]}}
    weights = importances(directory, results)
    store = Path(results["store_dir"]) if results.get("store_dir") else None
    rows = [[key, *(f"{weights.loc[key, m]:.2f}" for m in weights.columns)]
            for key in weights.index]
    text = (f"<h2>Setup optimisation: {html.escape(results['name'])}</h2><p>{len(done)} "
            f"completed trials of {len(trials)} ({html.escape(str(directory))}); objectives "
            + ", ".join(f"{m} ({d})" for m, d in zip(results["objectives"],
                                                     results["directions"], strict=True))
            + ". The reference setups (optimise.references, run on the same manoeuvres; '-' "
            "where a parameter is not one of theirs), trial 0 (the configured setup) and the "
            "quickest of the Pareto front:</p>"
            + html_table(columns, table_cells(shown[columns], digits))
            + "<p>Which parameters matter (Optuna's importance, per objective):</p>"
            + html_table(["parameter", *weights.columns], rows)
            + figure_html(out, name, f"{primary} against "
                          + " and ".join(others) + (
                              ", each trial coloured by its lift-off yaw velocity ratio"
                              if colour is not None else "")
                          + "; red rings: the Pareto front over all objectives; star: the "
                          "configured setup; open markers: the reference setups.")
            + f"<h3>The runs of {html.escape(results['name'])}</h3><p>Each setup's stored "
            "run of each manoeuvre, "
            + (f"in {html.escape(str(store))}" if store else
               "with no commit or time: the study does not name its store")
            + ":</p>"
            + html_table(["setup", "manoeuvre", "run id", "git commit", "simulated (UTC)"],
                         runs_rows(trials, references, store)))
    manoeuvres = [c.removeprefix("run_id.") for c in trials.columns if c.startswith("run_id.")]
    return Section([*paths], text, read=(
        f"setup optimisation {results['name']}: {len(trials)} trials of "
        f"{', '.join(manoeuvres)} ({directory})",))


def study_dirs(dirs: list[Path]) -> list[Path]:
    """The optimisation study folders among ``dirs``."""
    return [d for d in dirs if (d / storage.TRIALS).is_file()]
