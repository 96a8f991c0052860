"""The first simulation on a machine: its compile announced with a line every few seconds,
done by one process while the others wait for it (pipeline/job/run.py)."""

from __future__ import annotations

import fcntl
import logging
import threading
import time

import pytest

from lsd_core.simulate import loop_compiled
from pipeline.build import compose_inputs
from pipeline.job import run


@pytest.fixture
def cold(tmp_path, monkeypatch):
    """A cache without the loop until ``ready`` is set; beats every 0.05 s."""
    ready = threading.Event()
    monkeypatch.setattr(run, "loop_compiled", ready.is_set)
    monkeypatch.setattr(run, "cache_dir", lambda: tmp_path / "cache")
    monkeypatch.setattr(run, "HEARTBEAT_S", 0.05)
    return ready


def messages(caplog) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.name == "lsd_study"]


def test_a_cold_compile_is_announced_and_beats(cold, caplog):
    caplog.set_level(logging.INFO, logger="lsd_study")
    with run.compiled_once():
        time.sleep(0.3)  # the compile
        cold.set()
    lines = messages(caplog)
    assert lines[0].startswith("compiling the simulation: the first run of this code")
    assert len([m for m in lines if m.startswith("still compiling the simulation (")]) >= 3
    caplog.clear()
    with run.compiled_once():  # ready now: silent
        pass
    assert messages(caplog) == []


def test_a_second_process_waits_for_the_first_compile(cold, caplog, tmp_path):
    """While another holds the lock, this one waits (saying so), and finding the loop ready
    when it gets the lock, does not compile it again."""
    caplog.set_level(logging.INFO, logger="lsd_study")
    (tmp_path / "cache").mkdir()
    holder = (tmp_path / "cache" / "compile.lock").open("a")
    fcntl.flock(holder, fcntl.LOCK_EX)

    def finish_the_other_compile() -> None:
        time.sleep(0.3)
        cold.set()
        fcntl.flock(holder, fcntl.LOCK_UN)

    threading.Thread(target=finish_the_other_compile).start()
    entered = []
    with run.compiled_once():
        entered.append(cold.is_set())
    holder.close()
    lines = messages(caplog)
    assert entered == [True]  # the body ran after the other's compile
    assert lines[0] == "another process is compiling the simulation; waiting for it"
    assert any(m.startswith("still waiting for the compile (") for m in lines)
    assert not any(m.startswith("compiling") for m in lines)


def test_the_loop_is_ready_after_a_run():
    """After this process's first simulation its loop reads as compiled (no announcement for
    the next run)."""
    compose_inputs("manoeuvre.speed_mps=15").simulate()
    assert loop_compiled()
