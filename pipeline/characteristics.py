"""Locking characteristics of the five configured differentials, as a figure.

``python -m pipeline.characteristics --out DIR`` composes ``conf/`` once per ``diff`` option,
evaluates each model's equations (no vehicle simulation) and writes
``DIR/locking_characteristics.png`` and ``.svg``.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import numpy as np

from lsd_core.differential import KINDS, RPM_PER_RADPS, Differential
from pipeline.build import compose_config, differential_from_config

#: One colour per differential, used by every figure of the project.
DIFF_COLOURS = {"open": "#4d4d4d", "locked": "#d62728", "plate": "#1f77b4", "vc": "#2ca02c",
                "vcp": "#9467bd"}


def configured_differentials(overrides: tuple[str, ...] = ()) -> dict[str, Differential]:
    """Each ``diff`` option of ``conf/`` built into a :class:`Differential`."""
    return {kind: differential_from_config(compose_config(f"diff={kind}", *overrides).diff)
            for kind in KINDS}


def plot_characteristics(diffs: dict[str, Differential], out_dir: Path) -> list[Path]:
    """Write the characteristics figure; returns the files written."""
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "lsd-study"  # stable SVG ids: same input, same bytes
    import matplotlib.pyplot as plt

    t_d = np.linspace(-1500.0, 1500.0, 601)
    omega_rpm = np.linspace(0.0, 300.0, 301)
    omega = omega_rpm / RPM_PER_RADPS
    fig, axes = plt.subplots(2, 3, figsize=(14, 8), constrained_layout=True)

    ax = axes[0, 0]
    for rpm, style in ((0.0, "-"), (10.0, "--"), (60.0, ":")):
        ax.plot(t_d, diffs["plate"].locking_torque_nm(t_d, rpm / RPM_PER_RADPS), style,
                color=DIFF_COLOURS["plate"], label=f"plate, omega_d = {rpm:g} rpm")
    t_dd, t_dc = diffs["plate"].plate.critical_torques_nm(0.0)
    for t_crit in (t_dd, t_dc):
        ax.axvline(t_crit, color="0.6", lw=0.8)
    ax.annotate(f"preload region\nT_dc = {t_dc:.0f}, T_dd = {t_dd:.0f} N m",
                xy=(0.5 * (t_dd + t_dc), 30.0), xytext=(0, 60), textcoords="offset points",
                ha="center", fontsize=8, arrowprops={"arrowstyle": "->", "color": "0.4"})
    ax.set(xlabel="input torque T_d (N m), drive > 0, coast < 0",
           ylabel="locking torque T_lock (N m)", title="(a) plate: Eqs. 1-2")

    ax = axes[0, 1]
    plate = diffs["plate"].plate
    mu = plate.c_mu1 * np.tanh(plate.c_mu2_per_rpm * omega_rpm) + plate.c_mu3
    ax.plot(omega_rpm, mu, color=DIFF_COLOURS["plate"])
    ax.set(xlabel="speed difference omega_d (rpm)", ylabel="plate friction mu_p",
           title="(b) plate friction: Eq. 3", ylim=(0, None))

    ax = axes[0, 2]
    for kind in ("vc", "vcp"):
        ax.plot(omega_rpm, diffs[kind].locking_torque_nm(0.0, omega), color=DIFF_COLOURS[kind],
                label=f"{kind}, T_d = 0")
    ax.set(xlabel="speed difference omega_d (rpm)", ylabel="locking torque T_lock (N m)",
           title="(c) viscous coupling: Eq. 4")

    ax = axes[1, 0]
    shear = np.logspace(0, 5, 200)
    ax.loglog(shear, diffs["vc"].viscous.viscosity_m2ps(shear) * 1e6, color=DIFF_COLOURS["vc"])
    ax.set(xlabel="shear rate (1/s)", ylabel="kinematic viscosity (mm^2/s)",
           title="(d) VC fluid, Cross model, 25 degC")

    ax = axes[1, 1]
    for t_in, style in ((0.0, ":"), (300.0, "--"), (1000.0, "-")):
        ax.plot(omega_rpm, diffs["vcp"].locking_torque_nm(t_in, omega), style,
                color=DIFF_COLOURS["vcp"], label=f"vcp, T_d = {t_in:g} N m")
    ax.set(xlabel="speed difference omega_d (rpm)", ylabel="locking torque T_lock (N m)",
           title="(e) VCP: Eqs. 5-6")

    ax = axes[1, 2]
    for kind in KINDS:
        if kind != "locked":
            ax.plot(t_d, diffs[kind].locking_torque_nm(t_d, 30.0 / RPM_PER_RADPS),
                    color=DIFF_COLOURS[kind], label=kind)
    ax.plot([], [], color=DIFF_COLOURS["locked"], label="locked: spool, unbounded")
    ax.set(xlabel="input torque T_d (N m)", ylabel="locking torque T_lock (N m)",
           title="(f) all five at omega_d = 30 rpm")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.suptitle("Differential locking characteristics (configured parameters)")
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for ext in ("png", "svg"):
        path = out_dir / f"locking_characteristics.{ext}"
        _save_atomic(fig, path, ext)
        written.append(path)
    plt.close(fig)
    return written


def _save_atomic(fig, path: Path, ext: str) -> None:
    """Save a figure through a temporary file and rename, with no date in the metadata."""
    metadata = {"Date": None} if ext == "svg" else {"Software": None}
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=f".{ext}")
    os.close(fd)
    try:
        fig.savefig(tmp, format=ext, dpi=110, metadata=metadata)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("outputs/characteristics"))
    parser.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. diff.preload_n=0")
    args = parser.parse_args(argv)
    for path in plot_characteristics(configured_differentials(tuple(args.overrides)), args.out):
        print(path)


if __name__ == "__main__":
    main()
