"""Configuration: every group option composes and builds; bad values fail with one line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from hydra.errors import ConfigCompositionException

from lsd_core import ParameterError
from lsd_core.differential import KINDS
from pipeline.build import CONF_DIR, differential_from_config, tyre_from_config
from pipeline.characteristics import configured_differentials, plot_characteristics

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("kind", KINDS)
def test_every_diff_option_composes_and_builds(compose_cfg, kind):
    cfg = compose_cfg(f"diff={kind}")
    diff = differential_from_config(cfg.diff)
    assert diff.kind == kind
    assert (diff.plate is not None) == (kind in ("plate", "vcp"))
    assert (diff.viscous is not None) == (kind in ("vc", "vcp"))


def test_vcp_is_the_plate_and_vc_options_together(compose_cfg):
    plate = differential_from_config(compose_cfg("diff=plate").diff).plate
    vc = differential_from_config(compose_cfg("diff=vc").diff).viscous
    vcp = differential_from_config(compose_cfg("diff=vcp").diff)
    assert vcp.plate == plate and vcp.viscous == vc


@pytest.mark.parametrize("option", sorted(p.stem for p in (CONF_DIR / "tyre").glob("*.yaml")))
def test_every_tyre_option_builds(compose_cfg, option):
    tyre = tyre_from_config(compose_cfg(f"tyre={option}").tyre)
    mu_x, mu_y = tyre.peak_friction(tyre.coefficients.FNOMIN)
    assert 1.0 < mu_x < 2.5 and 1.0 < mu_y < 2.5


def test_slick_keeps_devbot_shape_with_slick_friction(compose_cfg):
    tyre = tyre_from_config(compose_cfg("tyre=slick").tyre)
    assert tyre.peak_friction(tyre.coefficients.FNOMIN) == pytest.approx((1.6, 1.6), rel=1e-3)
    assert tyre.coefficients.PKY1 == -75.5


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


def test_run_py_end_to_end(tmp_path):
    out = subprocess.run(
        [sys.executable, "run.py", "diff=vcp", f"hydra.run.dir={tmp_path}"],
        cwd=ROOT, capture_output=True, text=True, check=True, timeout=120)
    assert "diff vcp: T_lock" in out.stdout and "peak mu_x=1.600" in out.stdout


def test_characteristics_figure_written_and_reproducible(tmp_path):
    diffs = configured_differentials()
    assert set(diffs) == set(KINDS)
    first = plot_characteristics(diffs, tmp_path / "a")
    second = plot_characteristics(diffs, tmp_path / "b")
    for a, b in zip(first, second, strict=True):
        assert a.stat().st_size > 10_000
        assert a.read_bytes() == b.read_bytes()
    assert not list((tmp_path / "a").glob("*.tmp*")) and len(list((tmp_path / "a").iterdir())) == 2
