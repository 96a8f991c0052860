"""Configuration: every group option composes and builds; bad values fail with one line."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest
from helpers import DEVBOT, ROOT
from hydra.errors import ConfigCompositionException

from lsd_core import MagicFormula, ParameterError, TirFileError
from lsd_core.differentials import KINDS
from pipeline.build import (
    CONF_DIR,
    build_inputs,
    compose_group,
    compose_inputs,
    differential_from_config,
    plain,
    tyre_from_config,
)
from pipeline.characteristics import configured_differentials, write_characteristics
from pipeline.job import storage
from pipeline.job.identity import physics_config, run_id


@pytest.mark.parametrize("kind", KINDS)
def test_every_diff_option_composes_and_builds(compose_cfg, kind):
    cfg = compose_cfg(f"diff={kind}")
    diff = differential_from_config(cfg.diff)
    assert diff.kind == kind
    assert (getattr(diff, "plate", None) is not None) == (kind in ("plate", "vcp", "active"))
    assert (getattr(diff, "viscous", None) is not None) == (kind in ("vc", "vcp"))
    assert all(getattr(diff, part) is not None for part in type(diff).parts)


def test_vcp_is_the_plate_and_vc_options_together(compose_cfg):
    plate = differential_from_config(compose_cfg("diff=plate").diff).plate
    vc = differential_from_config(compose_cfg("diff=vc").diff).viscous
    vcp = differential_from_config(compose_cfg("diff=vcp").diff)
    assert vcp.plate == plate and vcp.viscous == vc


@pytest.mark.parametrize("option", sorted(p.stem for p in (CONF_DIR / "tyre").glob("*.yaml")))
def test_every_tyre_option_builds(compose_cfg, option):
    tyre = tyre_from_config(compose_cfg(f"tyre={option}").tyre)
    mu_x, mu_y = tyre.peak_friction(tyre.coefficients.FNOMIN)
    assert 0.8 < mu_x < 2.5 and 0.8 < mu_y < 2.5  # a road tyre to a racing slick


def test_passenger_tyre_is_the_files_own_and_holds_only_the_slow_corner(compose_cfg):
    """tyre=passenger: Pacejka's road tyre unscaled (not the slick's scaling), with the
    relaxation coefficients its file lacks; the car holds 15 m/s, and at 27.5 m/s it runs
    wide: a failed run naming the limit, not a crash."""
    cfg = compose_cfg("tyre=passenger")
    tyre = tyre_from_config(cfg.tyre)
    own = MagicFormula.from_tir(CONF_DIR / "tyre" / cfg.tyre.tir_file).coefficients
    assert tyre.coefficients._replace(PTX1=0.0, PTX2=0.0, PTX3=0.0) == own
    assert tyre.coefficients.PTX1 == cfg.tyre.transient.PTX1 > 0.0
    assert compose_inputs("tyre=passenger", "manoeuvre.speed_mps=15").simulate() \
        .summary.status == "ok"
    fast = compose_inputs("tyre=passenger", "manoeuvre.speed_mps=27.5").simulate().summary
    assert fast.status == "failed" and "manoeuvre.max_path_error_m=" in fast.error


def test_tir_file_from_conf_tyre_or_the_project_folder(compose_cfg):
    from_project = compose_cfg("tyre.tir_file=conf/tyre/tir/lsd_touring_slick_MF52.tir")
    assert tyre_from_config(from_project.tyre) == tyre_from_config(compose_cfg().tyre)
    with pytest.raises(TirFileError, match=r"^tyre.tir_file=tir/none.tir: no such file "
                       r"\(looked for \S+/conf/tyre/tir/none.tir and \S+/tir/none.tir\)$"):
        tyre_from_config(compose_cfg("tyre.tir_file=tir/none.tir").tyre)
    with pytest.raises(ParameterError, match=r"tyre\.transient\.PTX9"):
        MagicFormula.from_tir(DEVBOT).with_transient(PTX9=1.0)


def test_slick_is_the_devbot_fit_but_for_the_coefficients_it_gives_reasons_for(compose_cfg):
    """conf/tyre/slick.yaml: the derived file differs from the DevBot set only where a line
    says what it was and why; the friction levels are the config's scaling."""
    cfg = compose_cfg("tyre=slick")
    tyre = tyre_from_config(cfg.tyre)
    devbot = MagicFormula.from_tir(DEVBOT).coefficients
    path = CONF_DIR / "tyre" / cfg.tyre.tir_file
    reasoned = {line.split("=")[0].strip() for line in path.read_text().splitlines()
                if "$ was " in line}
    changed = {name for name, ours, theirs in zip(tyre.coefficients._fields, tyre.coefficients,
                                                  devbot, strict=True) if ours != theirs}
    assert changed - {"LMUX", "LMUY"} == reasoned
    scaling = cfg.tyre.scaling
    assert tyre.peak_friction(tyre.coefficients.FNOMIN) == pytest.approx(
        (devbot.PDX1 * scaling.LMUX, devbot.PDY1 * scaling.LMUY), rel=1e-12)
    assert 1.5 < devbot.PDY1 * scaling.LMUY < 2.0  # a dry racing slick


def test_override_reaches_the_physics(compose_cfg):
    diff = differential_from_config(compose_cfg("diff=plate", "diff.preload_n=0").diff)
    assert diff.locking_torque_nm(0.0, 0.0) == 0.0


def test_bad_value_fails_with_key_value_and_range(compose_cfg):
    cfg = compose_cfg("diff=plate", "diff.ramp_angle_drive_deg=95")
    with pytest.raises(ParameterError, match=r"^diff.ramp_angle_drive_deg=95.0: must be"):
        differential_from_config(cfg.diff)


def test_unknown_option_keeps_hydras_listing(compose_cfg):
    with pytest.raises(ConfigCompositionException, match="Available options"):
        compose_cfg("diff=spool")


@pytest.mark.parametrize("group", ["vehicle", "driver", "solver", "manoeuvre"])
def test_every_option_of_the_other_groups_builds(compose_cfg, group):
    options = sorted(p.stem for p in (CONF_DIR / group).glob("*.yaml"))
    assert options
    for option in options:
        inputs = build_inputs(compose_cfg(f"{group}={option}"))
        assert getattr(inputs, group) is not None


def test_wrong_type_and_unknown_key_fail_at_composition(compose_cfg):
    with pytest.raises(ConfigCompositionException, match="mass_kg"):
        compose_cfg("vehicle.mass_kg=heavy")
    with pytest.raises(ConfigCompositionException, match=r"Could not override 'vehicle\.mass'"):
        compose_cfg("vehicle.mass=1200")
    # appending a key gets past composition; building then names it
    with pytest.raises(ParameterError, match=r"^vehicle.mass=1200: unknown key$"):
        build_inputs(compose_cfg("+vehicle.mass=1200"))


def test_every_yaml_value_has_a_rationale():
    """Each value line of the vehicle, tyre and diff files carries a comment."""
    for group in ("vehicle", "tyre", "diff"):
        for path in (CONF_DIR / group).glob("*.yaml"):
            for line in path.read_text().splitlines():
                text = line.strip()
                if (not text or text.startswith(("#", "-")) or text.endswith(":")
                        or text.startswith(("kind:", "defaults"))):
                    continue
                assert "#" in line, f"{path.name}: {line}"


@pytest.mark.parametrize("kind", KINDS)
def test_a_diff_composed_alone_is_the_studys_diff(compose_cfg, kind):
    """compose_group (the characteristics' composition) gives the diff node of the full
    composition, with its schema and defaults list, also with an override of its keys."""
    assert plain(compose_group("diff", kind)) == plain(compose_cfg(f"diff={kind}").diff)
    if kind not in ("locked", "open"):  # no parameters
        node = plain(compose_cfg(f"diff={kind}").diff)
        key = next(k for k, v in node.items() if isinstance(v, float) and v != 0.0)
        value = 0.5 * node[key]
        assert plain(compose_group("diff", kind, f"diff.{key}={value}")) == plain(
            compose_cfg(f"diff={kind}", f"diff.{key}={value}").diff)


def test_characteristics_refuse_overrides_outside_the_diff(tmp_path):
    done = subprocess.run([sys.executable, "-m", "pipeline.characteristics", "--out",
                           str(tmp_path / "c"), "vehicle.mass_kg=900"], cwd=ROOT,
                          capture_output=True, text=True)
    assert done.returncode == 2 and done.stderr.strip().splitlines() == [
        "error: vehicle.mass_kg=900: the characteristics take diff.* overrides only (a "
        "differential's do not depend on the rest of the car)"]
    assert not (tmp_path / "c").exists()


def test_characteristics_stored_as_the_simulation_tables(tmp_path):
    first = write_characteristics(tmp_path / "a")
    second = write_characteristics(tmp_path / "b")
    for a, b in zip(first, second, strict=True):
        assert a.read_bytes() == b.read_bytes()
    storage.load_provenance(tmp_path / "a")
    tables = pq.read_table(tmp_path / "a" / "locking_tables.parquet").to_pandas()
    assert set(tables["diff"]) == set(KINDS) - {"locked"}  # the spool has no table
    vcp = configured_differentials()["vcp"].table()
    stored = tables[tables["diff"] == "vcp"]["t_lock_nm"].to_numpy()
    assert np.array_equal(stored, vcp.t_lock_nm.ravel())
    assert not list((tmp_path / "a").glob(".*tmp"))


def test_lsd_core_imports_only_numerics():
    """lsd_core is the physics: numpy, scipy and numba, no Hydra, pandas, pyarrow, matplotlib."""
    code = ("import sys, lsd_core, lsd_core.simulate, lsd_core.manoeuvre; "
            "print(sorted({m.split('.')[0] for m in sys.modules}))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True).stdout
    for forbidden in ("hydra", "omegaconf", "pandas", "pyarrow", "matplotlib"):
        assert f"'{forbidden}'" not in loaded, forbidden


def test_each_manoeuvre_kind_has_its_step(compose_cfg):
    """solver.dt_s null: the step is the manoeuvre kind's from solver.step_s; an explicit
    dt_s wins; the physics config (and so the run id) holds the step used, not the table."""
    assert build_inputs(compose_cfg()).solver.dt_s == 0.005  # the corner
    assert build_inputs(compose_cfg("manoeuvre=lap")).solver.dt_s == 0.0025
    assert build_inputs(compose_cfg("manoeuvre=skidpan", "solver.dt_s=0.001")).solver.dt_s \
        == 0.001
    physics = physics_config(compose_cfg())
    assert physics["solver"] == {"dt_s": 0.005, "log_interval_s": 0.01}
    base = run_id(physics)
    assert run_id(physics_config(compose_cfg("solver.step_s.skidpan=0.00125"))) == base
    assert run_id(physics_config(compose_cfg("solver.step_s.corner=0.0025"))) != base
    assert run_id(physics_config(compose_cfg("solver.dt_s=0.005"))) == base
    with pytest.raises(ParameterError, match=r"solver.step_s=.*gives no step for manoeuvre "
                                             r"kind 'skidpan' \(solver.dt_s is null\)"):
        build_inputs(compose_cfg("manoeuvre=skidpan", "~solver.step_s.skidpan"))
    with pytest.raises(ParameterError,
                       match=r"^solver.step_s.corner=-0.005: must be between 0 and 0.01 s"):
        build_inputs(compose_cfg("manoeuvre=skidpan", "solver.step_s.corner=-0.005"))
    # the log interval is judged against the step in use only, under its own key
    assert build_inputs(compose_cfg("manoeuvre=lap", "solver.log_interval_s=0.0025")) \
        .solver.log_interval_s == 0.0025
    with pytest.raises(ParameterError, match=r"^solver.log_interval_s=0.0025: must be a whole "
                                             r"multiple of dt_s=0.005"):
        build_inputs(compose_cfg("solver.log_interval_s=0.0025"))
