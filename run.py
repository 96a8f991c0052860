"""Hydra entry point: compose -> build lsd_core objects -> simulate (or reuse) -> store.

    python run.py diff=vcp manoeuvre.speed_mps=15
    python run.py -m +experiment=table1
"""

from __future__ import annotations

import sys

import hydra
from omegaconf import DictConfig

from pipeline import schema
from pipeline.launch import cli, hydra_private, jobs, plugins

schema.register()
cli.register()  # the help template's listing of conf/
plugins.use()  # the project's sweeper (and launcher) for Hydra's plugin scan
hydra_private.read_mode_from_command_line()  # the config composed once, not twice


@hydra.main(config_path="conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    jobs.run_job(cfg)


if __name__ == "__main__":
    cli.refuse_unrunnable(sys.argv[1:])
    cli.refuse_unknown_keys(sys.argv[1:])
    main()  # a multirun with failed jobs exits 1 from its summary callback
