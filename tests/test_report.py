"""Report, reproducibility check and notebook, on a small stored study made here."""

from __future__ import annotations

import html
import json
import math
import re
import shutil
import subprocess
import sys
import warnings
from collections import Counter
from pathlib import Path

import nbformat
import pandas as pd
import pyarrow.parquet as pq
import pytest
from nbclient import NotebookClient

from pipeline import explore
from pipeline.build import compose_inputs
from pipeline.job import storage
from pipeline.report import kit, paper, standard
from pipeline.report.page import write_report
from pipeline.results import load_study

ROOT = Path(__file__).resolve().parent.parent
FIGURES = ("fig02", "fig03", "fig04", "fig06", "fig07", "fig08", "fig09", "fig10", "fig11")
PRESENT, ABSENT = ("open", "vcp"), ("locked", "plate", "vc")


def run_py(*args):
    subprocess.run([sys.executable, *args], cwd=ROOT, check=True, capture_output=True,
                   text=True, timeout=600)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """Characteristics, a corner sweep (open, vcp at 15 and 27.5 m/s) and a skid pan sweep."""
    tmp = tmp_path_factory.mktemp("study")
    store = f"store_dir={tmp / 'store'}"
    run_py("-m", "pipeline.characteristics", "--out", str(tmp / "characteristics"))
    run_py("run.py", "-m", "diff=open,vcp", "manoeuvre.speed_mps=15,27.5", store,
           f"hydra.sweep.dir={tmp / 'corner'}")
    run_py("run.py", "-m", "diff=open,vcp", "manoeuvre=skidpan", store,
           f"hydra.sweep.dir={tmp / 'skidpan'}")
    return tmp


def dirs(tmp):
    return [tmp / "characteristics", tmp / "corner", tmp / "skidpan"]


@pytest.fixture(scope="module")
def report(study):
    """The study's report, written once (its figures drawn in this process, SVG too), with
    each file's hashes and each run folder's provenance reads counted: (folder, hashed,
    read, the files written)."""
    hashed, provenances = Counter(), Counter()
    sha256_file, read_provenance = storage.sha256_file, storage.read_provenance
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(storage, "sha256_file",
                      lambda path: hashed.update([str(path)]) or sha256_file(path))
        patch.setattr(storage, "read_provenance",
                      lambda run: provenances.update([str(run)]) or read_provenance(run))
        written = write_report(dirs(study), study / "report", svg=True, figure_workers=1)
    return study / "report", hashed, provenances, written


def test_report_writes_everything_and_is_byte_identical(study, report):
    """The same bytes whether the figures are drawn in forked workers or in this process
    (the ``report`` fixture's)."""
    _, _, _, here = report
    forked = write_report(dirs(study), study / "report_forked", svg=True)
    names = {p.name for p in forked}
    for fig in FIGURES:
        assert {f"{fig}.png", f"{fig}.svg"} <= names
    assert {"table1.csv", "table1.md", "table1.tex", "skidpan_limits.csv", "report.html"} <= names
    assert [p.name for p in forked] == [p.name for p in here]
    for a, b in zip(forked, here, strict=True):
        assert a.stat().st_size > 0
        assert a.read_bytes() == b.read_bytes(), a.name


def test_each_stored_file_is_read_and_hashed_once(report):
    """A report reads each run's provenance once and hashes each of its files once (the
    liftoff section's second response time reads its configs from the study)."""
    _, hashed, provenances, _ = report
    series = [p for p in hashed if p.endswith(storage.TIMESERIES)]
    assert len(series) == 6 and set(hashed.values()) == {1}
    assert len(provenances) == 7 and set(provenances.values()) == {1}  # 6 runs + the
    # characteristics


def test_the_page_leads_with_the_result_from_the_stored_numbers(study, report):
    """The first section states what was compared and the finding, with numbers computed
    from the stored runs (here open against VCP at 27.5 m/s: one of them slowest by the
    difference of their stored times); the car's parameters come after the figures."""
    page = html.unescape((report[0] / "report.html").read_text())
    runs = pq.read_table(study / "corner" / "summary.parquet").to_pandas()
    fast = runs[runs["speed_mps"] == 27.5].set_index("diff")["manoeuvre_time_s"]
    slow, quick = fast.idxmax(), fast.idxmin()
    sections = re.findall(r"<h2 id='s\d+'>(.*?)</h2>", page)
    assert sections[0] == "The result"
    assert sections.index("The car and tyre (from the stored configuration)") > sections.index(
        "Table 1: constant-velocity corner")
    first = page.split("<h2 id='s2'>")[0]
    assert (f"At 27.5 m/s on the limit the slowest is {slow}, "
            f"{fast[slow] - fast[quick]:.3f} s behind the quickest ({quick})") in first
    assert "the paper's slowest is open, 0.028 s behind the quickest" in first
    slow15 = runs[runs["speed_mps"] == 15.0]["manoeuvre_time_s"]
    assert f"lie within {slow15.max() - slow15.min():.3f} s of each other" in first


def test_tables_hold_the_stored_numbers_exactly(study, report):
    out = report[0]
    table = pd.read_csv(out / "table1.csv")
    runs = pq.read_table(study / "corner" / "summary.parquet").to_pandas()
    for _, run in runs.iterrows():
        for metric in ("manoeuvre_time_s", "peak_lateral_acceleration_mps2"):
            cell = table[(table["diff"] == run["diff"]) & (table["metric"] == metric)
                         & (table["speed_mps"] == run["speed_mps"])]
            assert cell["ours"].iloc[0] == run[metric]
            assert cell["difference"].iloc[0] == run[metric] - cell["paper"].iloc[0]
            assert cell["max_path_error_m"].iloc[0] == run["max_path_error_m"]
    # each time row is followed by the runs' maximum path errors (a car that runs wide drives
    # a longer path)
    md = (out / "table1.md").read_text().splitlines()
    times = [i for i, line in enumerate(md) if line.startswith("| Manoeuvre time (s)")]
    assert len(times) == 3 and all(md[i + 1].startswith("| Maximum path error (m)")
                                   for i in times)
    # missing runs are marked, not dropped: 30 cells whatever is stored
    assert len(table) == 30
    assert table[table["diff"].isin(ABSENT)]["ours"].isna().all()
    assert table[(table["speed_mps"] == 28.0)]["ours"].isna().all()
    assert "missing (7.097, -)" in (out / "table1.md").read_text()
    limits = pd.read_csv(out / "skidpan_limits.csv").set_index("diff")
    skid = pq.read_table(study / "skidpan" / "summary.parquet").to_pandas().set_index("diff")
    assert limits.loc["open", "ours"] == skid.loc["open", "lateral_acceleration_limit_mps2"]
    assert limits.loc["open", "paper"] == 14.9 and math.isnan(limits.loc["plate", "paper"])
    page = (out / "report.html").read_text()
    assert "no ok run for locked at 28 m/s" in page and "git commit" in page


def test_every_figure_has_data_for_every_present_differential(study, monkeypatch):
    figures = {}

    def keep(fig, study, out, name):
        figures[name] = fig
        return []
    monkeypatch.setattr(paper, "save", keep)
    write_report(dirs(study), study / "report_figs", figure_workers=1)  # kept here
    for name in ("fig06", "fig08", "fig10"):
        for ax in figures[name].axes:
            labels = {line.get_label() for line in ax.get_lines()}
            assert set(PRESENT) <= labels, (name, labels)
            assert not labels & set(ABSENT)
        texts = " ".join(t.get_text() for ax in figures[name].axes for t in ax.texts)
        assert "missing: locked, plate, vc" in texts
    for name in ("fig02", "fig03", "fig04", "fig07", "fig09", "fig11"):
        assert all(ax.get_lines() for ax in figures[name].axes), name


def test_corrupt_and_altered_results_are_caught(study):
    sweep = study / "tampered"
    shutil.copytree(study / "corner", sweep, copy_function=shutil.copyfile)
    rows = pq.read_table(sweep / "summary.parquet").to_pylist()
    # 1. truncate job 0's time series
    truncated = sweep / rows[0]["timeseries"]
    truncated.write_bytes(truncated.read_bytes()[:1000])
    # 2. alter one stored number of job 1 and make its checksum match again
    altered = sweep / rows[1]["timeseries"]
    table = pq.read_table(altered).to_pandas()
    table.loc[100, "fy_fl_n"] += 1.0
    storage.write_table(storage.pa.Table.from_pandas(table, preserve_index=False), altered)
    provenance_path = altered.parent / storage.PROVENANCE
    provenance = json.loads(provenance_path.read_text())
    provenance["sha256"][storage.TIMESERIES] = storage.sha256_file(altered)
    storage.write_json(provenance, provenance_path)

    done = subprocess.run([sys.executable, "-m", "pipeline.verify", str(sweep)], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 1
    lines = done.stdout.splitlines()
    assert "MISMATCH" in lines[1] and "corrupt" in lines[1] and rows[0]["run_id"] in lines[1]
    assert "MISMATCH" in lines[2] and "fy_fl_n" in lines[2]
    assert " ok " in lines[3] and " ok " in lines[4]
    # the notebook's loader (the report's) names the truncated file and marks the run corrupt
    loaded = load_study([sweep])
    assert loaded.runs.loc[loaded.runs["run_id"] == rows[0]["run_id"], "status"].tolist() == [
        "corrupt"]
    assert any(str(truncated.parent) in gap and "checksum" in gap for gap in loaded.gaps)
    # the report shows the truncated run as a gap, not as data
    out = study / "report_tampered"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        write_report([sweep], out)
    assert any("corrupt run" in str(w.message) for w in caught)
    table1 = pd.read_csv(out / "table1.csv")
    cell = table1[(table1["diff"] == rows[0]["diff"]) & (table1["speed_mps"] == 15.0)]
    assert cell["ours"].isna().all()


def test_verify_passes_on_untouched_results(study):
    done = subprocess.run([sys.executable, "-m", "pipeline.verify", str(study / "skidpan")],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "2 runs, 0 mismatched or corrupt" in done.stdout


@pytest.fixture(scope="module")
def preload(tmp_path_factory):
    """A user's own sweep: the plate differential's preload at a Table 1 speed."""
    tmp = tmp_path_factory.mktemp("preload")
    run_py("run.py", "-m", "diff=plate", "diff.preload_n=0,2000,4000", "manoeuvre.speed_mps=15",
           f"store_dir={tmp / 'store'}", f"hydra.sweep.dir={tmp / 'sweep'}")
    return tmp / "sweep"


def run_notebook(sweep: Path, monkeypatch) -> list[dict]:
    """Execute the stored notebook as Jupyter does, its kernel started in notebooks/ (the
    project not on the kernel's path), on ``sweep``; the outputs of its code cells."""
    stored = nbformat.read(ROOT / "notebooks" / "analysis.ipynb", as_version=4)
    assert all(not c.get("outputs") for c in stored.cells if c.cell_type == "code")
    monkeypatch.setenv("LSD_SWEEP_DIR", str(sweep))
    monkeypatch.delenv("PYTHONPATH", raising=False)
    NotebookClient(stored, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(ROOT / "notebooks")}}).execute()
    return [o for c in stored.cells if c.cell_type == "code" for o in c.get("outputs", [])]


@pytest.mark.parametrize(("sweep", "swept", "figures"), [
    ("corner", "diff, manoeuvre.speed_mps", 3),
    ("skidpan", "diff", 3),
    ("preload", "diff.preload_n", 3),
])
def test_notebook_runs_on_any_sweep_from_its_folder(study, preload, monkeypatch, sweep, swept,
                                                    figures):
    """The notebook on the paper's corner and skid pan sweeps and on a user's preload sweep:
    the swept parameters found, every headline plot, channels and comparison drawn."""
    outputs = run_notebook(preload if sweep == "preload" else study / sweep, monkeypatch)
    printed = "".join(o.get("text", "") for o in outputs)
    assert f"swept: {swept}\n" in printed
    assert sum("image/png" in o.get("data", {}) for o in outputs) >= figures
    tables = "".join(o.get("data", {}).get("text/plain", "") for o in outputs)
    assert "B - A" in tables
    assert "manoeuvre_time_s" in tables or "lateral_acceleration_limit_mps2" in tables
    assert not [o for o in outputs if o.get("output_type") == "error"]
    assert not [o for o in outputs if o.get("name") == "stderr"]


def test_report_on_a_users_sweep_explains_itself_and_stands_alone(preload, tmp_path):
    """A preload sweep: its own section (the preload dependence, every job), which runs fill
    Table 1 stated, the page self-contained (read from a copy elsewhere), no -0.00, no
    matplotlib warnings."""
    out = tmp_path / "report"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        written = {p.name for p in write_report([preload], out)}
    assert not [w for w in caught if "artists" in str(w.message)]
    assert {"swept_0.png", "swept_0.csv", "swept_0.md"} <= written
    stored = pq.read_table(preload / "summary.parquet").to_pandas()
    table = pd.read_csv(out / "swept_0.csv")
    assert sorted(table["diff.preload_n"]) == [0.0, 2000.0, 4000.0]
    assert list(table["manoeuvre_time_s"]) == list(stored["manoeuvre_time_s"])
    moved = tmp_path / "elsewhere" / "copy.html"
    moved.parent.mkdir()
    shutil.copyfile(out / "report.html", moved)
    page = moved.read_text()
    assert "What was swept" in page and "varying diff.preload_n" in page
    assert "plate, corner at 15 m/s: 3 runs differ in diff.preload_n" in page
    assert "The Influence of Torque and Speed Sensitive Differential" in page
    assert "mass_kg" in page and "lsd_touring_slick_MF52.tir" in page
    assert "docs/reproduction.md" in page
    images = re.findall(r"<img src='([^']*)'", page)
    assert len(images) == 10 and all(src.startswith("data:image/png;base64,") for src in images)
    # no file it needs beside it (in-page links to its own sections are fine)
    assert not re.findall(r"(?:src|href)=['\"](?!data:|#)", page)
    for text in (page, (out / "swept_0.md").read_text(), (out / "table1.md").read_text()):
        assert not re.search(r"-0\.0+(?![0-9])", text)  # a zero printed as -0.00


def test_the_notebooks_default_pair_differs_in_one_thing():
    """Two runs differing in the differential only where it was swept; else in the one
    parameter that differs; None when no two runs differ in one thing alone."""
    runs = pd.DataFrame({"job": range(4), "status": "ok", "manoeuvre": "corner",
                         "diff": ["open", "open", "vcp", "vcp"],
                         "manoeuvre.speed_mps": [15.0, 28.0, 15.0, 28.0]})
    assert explore.one_change_pair(runs) == (0, 2)
    assert explore.one_change_pair(runs[runs["diff"] == "vcp"]) == (2, 3)
    assert explore.one_change_pair(runs.iloc[[0, 3]]) is None  # both differ
    assert explore.one_change_pair(runs.assign(status=["ok", "failed", "failed", "ok"])) \
        is None


def test_numbers_never_print_as_negative_zero():
    assert kit.fmt(-0.0001, 3) == "0.000" and kit.fmt(-0.0001, 3, sign=True) == "+0.000"
    assert kit.fmt(-0.0006, 3) == "-0.001" and kit.fmt(float("nan"), 2) == "-"


def test_sweep_paths_are_found_from_the_project_folder(tmp_path, monkeypatch):
    (tmp_path / "outputs" / "s").mkdir(parents=True)
    monkeypatch.chdir(tmp_path / "outputs")
    assert explore.sweep_dir("s", tmp_path) == tmp_path / "outputs" / "s"  # as given
    assert explore.sweep_dir("outputs/s", tmp_path) == tmp_path / "outputs" / "s"  # project
    with pytest.raises(FileNotFoundError, match="nor in the project"):
        explore.sweep_dir("outputs/none", tmp_path)


@pytest.fixture(scope="module")
def standard_tests(tmp_path_factory):
    """Small sweeps of the three tests beyond the paper."""
    tmp = tmp_path_factory.mktemp("standard")
    store = f"store_dir={tmp / 'store'}"
    run_py("run.py", "-m", "diff=open,torsen", "manoeuvre=split_mu", store,
           f"hydra.sweep.dir={tmp / 'split_mu'}")
    run_py("run.py", "-m", "diff=open,locked", "manoeuvre=liftoff",
           "manoeuvre.initial_lateral_acceleration_mps2=6,12",
           "manoeuvre.response_times_s=[1.0,0.5]", store, f"hydra.sweep.dir={tmp / 'liftoff'}")
    run_py("run.py", "-m", "diff=open", "manoeuvre=steady_circle", store,
           f"hydra.sweep.dir={tmp / 'steady_circle'}")
    run_py("run.py", "-m", "diff=open,vcp", "manoeuvre=lap", store,
           f"hydra.sweep.dir={tmp / 'lap'}")
    return tmp


def test_the_lap_section_tiles_the_lap_into_corners(standard_tests):
    """The lap section's table holds the stored lap times; its corners (found from the stored
    path) tile the lap, so each differential's entry and exit gains add up to its lap time
    against the open differential's; its four figures are written and on the page."""
    out = standard_tests / "report_lap"
    written = {p.name for p in write_report([standard_tests / "lap"], out)}
    figures = {f"lap_BrandsHatch_{k}.png" for k in ("delta", "map", "corners")}
    assert figures | {"lap_BrandsHatch.csv", "lap_BrandsHatch_corners.csv"} <= written
    stored = pq.read_table(standard_tests / "lap" / "summary.parquet").to_pandas()
    table = pd.read_csv(out / "lap_BrandsHatch.csv").set_index("diff")
    lap = stored.set_index("diff")["lap_time_s"]
    assert dict(table["lap_time_s"]) == dict(lap)
    corners = pd.read_csv(out / "lap_BrandsHatch_corners.csv")
    assert 6 <= len(corners) <= 14 and (corners["radius_m"] < 250.0).all()
    assert corners["apex_m"].is_monotonic_increasing
    gained = corners["vcp_entry_s"].sum() + corners["vcp_exit_s"].sum()
    assert gained == pytest.approx(lap["vcp"] - lap["open"], abs=1e-4)
    page = (out / "report.html").read_text()
    assert "A flying lap" in page and "Brands Hatch" in page
    assert all(f"alt='{name.removesuffix('.png')}'" in page for name in figures)


def test_report_sections_of_the_standard_tests(standard_tests):
    """Each test's section: its figures, and a table holding the stored numbers exactly."""
    sweeps = [standard_tests / n for n in ("split_mu", "liftoff", "steady_circle")]
    written = {p.name for p in write_report(sweeps, standard_tests / "report")}
    for name in ("liftoff_reaction", "liftoff_traces", "split_mu", "steady_circle"):
        assert f"{name}.png" in written
    out = standard_tests / "report"
    for test, column in (("split_mu", "manoeuvre_time_s"),
                         ("liftoff", "liftoff_yaw_velocity_ratio"),
                         ("steady_circle", "understeer_gradient_degpg")):
        stored = pq.read_table(standard_tests / test / "summary.parquet").to_pandas()
        table = pd.read_csv(out / f"{test}.csv")
        assert sorted(table[column]) == sorted(stored[column]), test
    assert "liftoff_reaction_0.5s.png" in written  # a figure for each response time asked
    page = (out / "report.html").read_text()
    assert "Lift-off in a turn (ISO 9816)" in page and "Split-friction acceleration" in page
    assert "<img src='data:image/png;base64," in page and "alt='steady_circle'" in page
    assert "Known gaps against the paper" not in page  # no paper run here
    assert "What was swept" not in page  # every sweep has its test's section


def test_a_manoeuvre_without_its_own_section_gets_the_sweep_section(standard_tests,
                                                                    monkeypatch):
    """A manoeuvre the report has no section for (a new one) is still reported: its sweep's
    jobs and numbers, even when it varies only the differential."""
    monkeypatch.delitem(standard.SECTIONS, "split_mu")
    out = standard_tests / "report_unsectioned"
    written = {p.name for p in write_report([standard_tests / "split_mu"], out)}
    assert {"swept_0.png", "swept_0.csv"} <= written and "split_mu.png" not in written
    table = pd.read_csv(out / "swept_0.csv")
    stored = pq.read_table(standard_tests / "split_mu" / "summary.parquet").to_pandas()
    assert list(table["max_steer_correction_rad"]) == list(stored["max_steer_correction_rad"])
    assert "varying diff" in (out / "report.html").read_text()


def test_liftoff_values_at_a_later_response_time_are_the_runs_own(standard_tests):
    """The report reads Annex B's values at a second response time from the stored time
    series: the same numbers as a run that asks for that time first (its summary)."""
    study = load_study([standard_tests / "liftoff"])
    runs = study.runs[study.runs["status"] == "ok"]
    at_half = standard.reaction_at(study, runs, 0.5)
    for _, row in at_half.iterrows():
        own = compose_inputs(f"diff={row['diff']}", "manoeuvre=liftoff",
                             "manoeuvre.response_times_s=[0.5]",
                             "manoeuvre.initial_lateral_acceleration_mps2="
                             f"{row['manoeuvre.initial_lateral_acceleration_mps2']}"
                             ).simulate().summary
        for name in ("liftoff_yaw_velocity_ratio", "liftoff_yaw_angle_difference_rad",
                     "liftoff_path_radius_ratio", "liftoff_mean_deceleration_mps2"):
            assert row[name] == getattr(own, name), name


#: Run first in the page (the browser test's copy): records script errors and console errors,
#: then on load whether every image decoded and every contents link has its target.
BROWSER_CHECK = """<script>
window.__errors = [];
window.addEventListener('error', e => window.__errors.push('error: ' + e.message));
const consoleError = console.error;
console.error = (...a) => { window.__errors.push('console: ' + a.join(' '));
                            consoleError(...a); };
window.addEventListener('load', () => {
  const images = [...document.images];
  const links = [...document.querySelectorAll("nav a[href^='#']")];
  const out = document.createElement('pre');
  out.id = 'browser-check';
  out.textContent = JSON.stringify({
    images: images.length,
    undecoded: images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt),
    links: links.length,
    dead: links.filter(a => !document.getElementById(a.getAttribute('href').slice(1)))
               .map(a => a.getAttribute('href')),
    errors: window.__errors});
  document.body.appendChild(out);
});
</script>"""


def chromium(*args: str) -> subprocess.CompletedProcess:
    """Debian's Chromium, headless (as root it needs no sandbox)."""
    return subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu",
                           "--hide-scrollbars", *args], capture_output=True, text=True,
                          timeout=120, check=True)


def test_the_report_page_in_a_browser(report):
    """The page in headless Chromium: no script or console error, every figure decodes, every
    contents link lands on its section; and a screenshot of its first screen (1280 x 900) in
    outputs/browser/ for a person to look at."""
    if shutil.which("chromium") is None:
        pytest.skip("no chromium on this machine: the report's browser test needs Debian's "
                    "chromium package (.ci/run installs it)")
    out = report[0]
    page = (out / "report.html").read_text()
    checked = out / "report_checked.html"
    checked.write_text(page.replace("<head>", "<head>" + BROWSER_CHECK, 1))
    dom = chromium("--virtual-time-budget=10000", "--dump-dom", checked.as_uri()).stdout
    found = re.search(r"<pre id=\"browser-check\">(.*?)</pre>", dom, re.S)
    assert found, dom[-2000:]
    result = json.loads(html.unescape(found.group(1)))
    figures = page.count("<figure>")
    assert result["images"] == figures > 0 and result["undecoded"] == []
    assert result["links"] == page.count("<h2 id=") > 5 and result["dead"] == []
    assert result["errors"] == []
    shots = ROOT / "outputs" / "browser"
    shots.mkdir(parents=True, exist_ok=True)
    chromium("--window-size=1280,900", f"--screenshot={shots / 'report_first_screen.png'}",
             (out / "report.html").as_uri())
    assert (shots / "report_first_screen.png").stat().st_size > 10_000
