"""Tests of sweeps (``certify.sweep``, ``certify sweep``): the rows equal the
single-problem path and the paper's printed equations; the designs are the grid's
combinations and a true Latin hypercube; every engine gives the same table;
checkpoints survive SIGKILL and a dying worker; refusals name the file and the
field; plots are drawn."""

from __future__ import annotations

import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from factories import MASS, shipped
from paper_equations import printed_area

from certify.cli import main
from certify.errors import CertifyError, ProblemError
from certify.problem import load_problem
from certify.sweep import engine as engine_module
from certify.sweep import load_sweep, run_sweep
from certify.sweep.designs import design_overrides
from certify.sweep.engine import ProcessEngine, SerialEngine, make_engine
from certify.sweep.plots import sweep_figures, write_plots
from certify.workspace import certified_set

F3 = shipped("acc2004-table1-xy-F3")


def sweep_file(tmp_path: Path, body: str, name: str = "sweep.toml",
               problem: Path = F3) -> Path:
    path = tmp_path / name
    path.write_text(f'problem = "{problem}"\n' + body)
    return path


GRID = """metrics = ["area", "certified", "min_tension", "pass"]
[grid]
"controller.eta" = { from = 0.05, to = 0.4, num = 4 }
"robot.mass" = [9.0, 14.0]
"""


# --------------------------------------------------------------------------- designs


def test_a_grid_is_every_combination_first_parameter_slowest(tmp_path):
    sweep = load_sweep(sweep_file(tmp_path, GRID))
    values = design_overrides(sweep)
    etas = [0.05, 0.05 + 0.35 / 3, 0.05 + 0.7 / 3, 0.4]
    assert values["controller.eta"] == pytest.approx([e for e in etas for _ in (0, 1)])
    assert values["robot.mass"] == [9.0, 14.0] * 4
    assert sweep.size == 8 and sweep.parameters == ("controller.eta", "robot.mass")


def test_a_log_axis_is_geometric(tmp_path):
    sweep = load_sweep(sweep_file(tmp_path, '[grid]\n"controller.eta" = '
                                  '{ from = 0.01, to = 1.0, num = 3, spacing = "log" }\n'))
    assert design_overrides(sweep)["controller.eta"] == pytest.approx([0.01, 0.1, 1.0])


def test_a_latin_hypercube_puts_one_design_in_each_stratum(tmp_path):
    sweep = load_sweep(sweep_file(tmp_path, """[sample]
n = 50
seed = 7
[sample.ranges]
"controller.eta" = [0.05, 0.5]
"robot.mass" = { from = 5.0, to = 20.0, spacing = "log" }
"""))
    values = design_overrides(sweep)
    eta = np.array(values["controller.eta"])
    mass = np.array(values["robot.mass"])
    # each of the 50 equal strata of each range (log strata for the log range) once
    strata_eta = np.floor((eta - 0.05) / 0.45 * 50).astype(int)
    strata_mass = np.floor(np.log(mass / 5.0) / np.log(4.0) * 50).astype(int)
    assert sorted(strata_eta) == list(range(50)) and sorted(strata_mass) == list(range(50))
    assert design_overrides(load_sweep(sweep.path)) == values        # same file, same designs


def test_a_uniform_sample_lies_in_its_ranges_and_depends_on_the_seed(tmp_path):
    body = '[sample]\nn = 200\nmethod = "uniform"\nseed = {}\n[sample.ranges]\n' \
           '"robot.mass" = [8.0, 9.0]\n'
    a = design_overrides(load_sweep(sweep_file(tmp_path, body.format(1), "a.toml")))
    b = design_overrides(load_sweep(sweep_file(tmp_path, body.format(2), "b.toml")))
    assert 8.0 <= min(a["robot.mass"]) and max(a["robot.mass"]) <= 9.0
    assert a != b


# --------------------------------------------------------------------------- answers


def test_rows_equal_the_printed_equations_and_the_single_problem_path(tmp_path):
    result = run_sweep(load_sweep(sweep_file(tmp_path, GRID)))
    table = result.table
    assert list(table.index) == list(range(8))
    base = load_problem(F3)
    for i, row in table.iterrows():
        eta, mass = row["controller.eta"], row["robot.mass"]
        # the seed's own method (paper): four times Eqs. 36-41's first quadrant
        assert row["area"] == pytest.approx(printed_area(eta, 3.0, mass), rel=1e-9), i
        from certify.overrides import with_overrides

        design = with_overrides(base, {"controller.eta": eta, "robot.mass": mass})
        assert row["area"] == pytest.approx(certified_set(design).area, rel=1e-12)
        assert row["reason"] == ""


def test_a_refused_design_is_a_row_with_its_reason(tmp_path):
    sweep = load_sweep(sweep_file(tmp_path, '[grid]\n"robot.mass" = [11.0, -1.0]\n'))
    table = run_sweep(sweep).table
    assert len(table) == 2
    assert table.loc[0, "area_status"] == "certified" and table.loc[0, "reason"] == ""
    assert pd.isna(table.loc[1, "area"]) and table.loc[1, "area_status"] == "refused"
    assert "(design 1): robot.mass must be within the supported range" in table.loc[1, "reason"]


def test_a_vector_component_and_a_whole_vector_can_vary(tmp_path):
    sweep = load_sweep(sweep_file(tmp_path, '[grid]\n"disturbance.force" = '
                                  '[[3.0, 3.0, 0.0], [1.0, 2.0, 0.0]]\n'
                                  '"controller.eta[1]" = [0.1, 0.3]\n'))
    table = run_sweep(sweep).table
    assert table.loc[0, "area"] == pytest.approx(printed_area(0.1, 3.0), rel=1e-9)
    assert table.loc[2, "disturbance.force"] == [1.0, 2.0, 0.0]
    # η_y = 0.3 only: the x-y area lies strictly between η = 0.1's and η = 0.3's
    eta_y = table.loc[1, "area"]
    assert printed_area(0.3, 3.0) < eta_y < printed_area(0.1, 3.0)


# --------------------------------------------------------------------------- engines


def test_every_engine_gives_the_same_table(tmp_path):
    sweep = load_sweep(sweep_file(tmp_path, "chunk_size = 3\n" + GRID))
    serial = run_sweep(sweep, engine=SerialEngine()).table
    pool = run_sweep(sweep, engine=ProcessEngine(2)).table
    pd.testing.assert_frame_equal(serial, pool)


def test_a_dask_local_cluster_gives_the_same_table(tmp_path):
    sweep = load_sweep(sweep_file(tmp_path, "chunk_size = 3\n" + GRID))
    serial = run_sweep(sweep, engine=SerialEngine()).table
    dask = run_sweep(sweep, engine=make_engine(scheduler="local:2")).table
    pd.testing.assert_frame_equal(serial, dask)


def test_two_sweeps_on_one_scheduler_get_their_own_results(tmp_path):
    from dask.distributed import LocalCluster

    from certify.sweep.designs import design_overrides
    from certify.sweep.engine import DaskEngine
    from certify.sweep.run import chunks_of, sweep_problem

    a = load_sweep(sweep_file(tmp_path, 'chunk_size = 1\n[grid]\n"robot.mass" = '
                              '[9.0, 10.0, 11.0, 12.0]\n', "a.toml"))
    b = load_sweep(sweep_file(tmp_path, 'chunk_size = 1\n[grid]\n"controller.eta" = '
                              '[0.1, 0.2, 0.3, 0.4]\n', "b.toml"))
    with LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=":0") as cluster:
        engine = DaskEngine(1, cluster.scheduler_address)
        # a's chunks are on the scheduler, not yet collected, while b runs whole: the
        # same chunk numbers from the same process must not share a task
        first = engine.run(sweep_problem(a), chunks_of(a, design_overrides(a)), a.metrics,
                           a.method)
        got_a = [next(first)]
        got_b = run_sweep(b, engine=engine).table
        got_a += list(first)
    table_a = pd.concat([t for _, t in sorted(got_a, key=lambda r: r[0])])
    pd.testing.assert_frame_equal(table_a, run_sweep(a).table)
    pd.testing.assert_frame_equal(got_b, run_sweep(b).table)


REAL_EVALUATE_CHUNK = engine_module.evaluate_chunk


def chunk_or_die(problem, chunk, metrics, method):
    """Chunk 1's first worker dies (a marker file beside the problem file says it did)."""
    marker = Path(problem.path).parent / "died"
    if chunk.index == 1 and not marker.exists():
        marker.touch()
        os._exit(1)
    return REAL_EVALUATE_CHUNK(problem, chunk, metrics, method)


def test_a_lost_worker_s_chunk_is_run_again(tmp_path, monkeypatch):
    problem = tmp_path / "f3.toml"
    problem.write_bytes(F3.read_bytes())
    # the engine submits the patched function, by reference: its workers import this
    # module and run it
    monkeypatch.setattr(engine_module, "evaluate_chunk", chunk_or_die)
    sweep = load_sweep(sweep_file(tmp_path, "chunk_size = 2\n" + GRID, problem=problem))
    table = run_sweep(sweep, engine=ProcessEngine(2)).table
    assert (tmp_path / "died").exists()
    monkeypatch.undo()
    pd.testing.assert_frame_equal(table, run_sweep(sweep).table)


def test_engines_are_chosen_by_the_options():
    assert isinstance(make_engine(1), SerialEngine)
    assert make_engine(3).describe() == "a local process pool of 3 workers"
    assert make_engine(scheduler="local:2").describe() == "a Dask LocalCluster of 2 workers"
    assert "tcp://h:8786" in make_engine(scheduler="tcp://h:8786").describe()
    for bad in ("local:0", "local:x", "udp://h:1", "tcp://"):
        with pytest.raises(CertifyError, match=r"--scheduler: expected local:N"):
            make_engine(scheduler=bad)


# --------------------------------------------------------------------------- checkpoints

# box_area is evaluated design by design: slow enough that every kill below lands
# while the sweep runs
SLOW_GRID = """metrics = ["area", "chebyshev_radius", "certified", "min_tension", "box_area"]
method = "phase"
chunk_size = 2
[grid]
"controller.eta" = { from = 0.05, to = 0.5, num = 40 }
"robot.mass" = [9.0, 14.0]
"""


@pytest.fixture(scope="module")
def clean_run(tmp_path_factory) -> tuple[bytes, float]:
    """The table of an uninterrupted run of SLOW_GRID, and its wall time (s) as the
    killed runs start it: a process of its own."""
    folder = tmp_path_factory.mktemp("clean")
    sweep = sweep_file(folder, SLOW_GRID)
    started = time.time()
    proc = _cli("sweep", str(sweep), "-o", str(folder / "clean.csv"), "--workers", "1", "-q")
    assert proc.wait() == 0
    return (folder / "clean.csv").read_bytes(), time.time() - started


def _cli(*args: str, cwd: Path | None = None) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "certify", *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


#: When the run is killed: once this many chunks are on disk, or after this share of
#: a clean run's wall time (while it starts, or between two chunks' writes: a share,
#: not seconds, so that a fast machine does not finish first), three of them drawn
#: at random (seeded, so that a failure can be replayed).
_MOMENTS = random.Random(13)
KILLS = [("chunks", 1), ("chunks", 12), ("share", 0.1), ("share", 0.45),
         *(("share", round(_MOMENTS.uniform(0.08, 0.9), 3)) for _ in range(3))]


#: Attempts at killing a run at a share of the clean run's time: a run that ends
#: first (the clean run was timed on a busier minute) is started again with the
#: moment halved.
ATTEMPTS = 4


def _killed_run(sweep: Path, parts: Path, when: str, after: float) -> bool:
    """Start ``sweep`` and SIGKILL it at the moment ``when``/``after`` says; False if it
    ended first."""
    out = parts.with_suffix("")
    proc = _cli("sweep", str(sweep), "-o", str(out), "--workers", "1")
    started = time.time()
    while time.time() < started + 120 and proc.poll() is None:
        if (len(list(parts.glob("chunk-*.pkl"))) >= after if when == "chunks"
                else time.time() - started >= after):
            break
        time.sleep(0.01)
    if proc.poll() is not None:
        proc.wait()
        return False
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    # killed after its table was written (it is written whole or not at all): that
    # run ended first too
    return not out.exists()


@pytest.mark.parametrize(("when", "after"), KILLS)
def test_resume_after_sigkill_equals_a_clean_run(tmp_path, clean_run, when, after):
    sweep = sweep_file(tmp_path, SLOW_GRID)
    out = tmp_path / "out.csv"
    parts = tmp_path / "out.csv.parts"
    table, seconds = clean_run
    moment = after if when == "chunks" else after * seconds
    for _ in range(1 if when == "chunks" else ATTEMPTS):
        if _killed_run(sweep, parts, when, moment):
            break
        # ended before the kill: its table is the clean one; start afresh, earlier
        assert out.read_bytes() == table
        out.unlink()
        shutil.rmtree(parts, ignore_errors=True)
        moment *= 0.5
    else:
        pytest.fail("the sweep ended before every kill: nothing was tested")
    assert not out.exists()
    assert main(["sweep", str(sweep), "-o", str(out), "--workers", "1", "--resume",
                 "-q"]) == 0
    assert not parts.exists()
    assert out.read_bytes() == table


def test_resume_reuses_finished_chunks_and_says_so(tmp_path):
    sweep = load_sweep(sweep_file(tmp_path, "chunk_size = 2\n" + GRID))
    out = tmp_path / "out.parquet"
    from certify.sweep.checkpoint import Checkpoints, checkpoint_key

    store, _ = Checkpoints.open(out, checkpoint_key(sweep.digest, sweep.chunk, sweep.size),
                                resume=False)
    first = run_sweep(sweep).table
    store.save(0, first.iloc[:2])
    store.save(2, first.iloc[4:6])
    result = run_sweep(sweep, out, resume=True)
    assert (result.reused, result.computed) == (2, 2)
    pd.testing.assert_frame_equal(pd.read_parquet(out), first)
    from certify.sweep.summary import format_summary

    assert "computed 2 of 4 chunks on this process, 2 reused from checkpoints" in \
        format_summary(result)


def test_checkpoints_of_another_sweep_file_are_not_reused(tmp_path):
    sweep = load_sweep(sweep_file(tmp_path, "chunk_size = 2\n" + GRID))
    out = tmp_path / "out.csv"
    from certify.sweep.checkpoint import Checkpoints

    store, _ = Checkpoints.open(out, "a key of another sweep", resume=False)
    stale = run_sweep(sweep).table.iloc[:2].copy()
    stale["area"] = 123.0                        # would show if it were reused
    store.save(0, stale)
    result = run_sweep(sweep, out, resume=True)
    assert result.reused == 0 and "different sweep file" in result.notes[0]
    assert (pd.read_csv(out)["area"] != 123.0).all()


# --------------------------------------------------------------------------- the command


def test_the_command_writes_the_table_and_prints_a_summary(tmp_path, capsys):
    sweep = sweep_file(tmp_path, GRID)
    out = tmp_path / "out.csv"
    assert main(["sweep", str(sweep), "-o", str(out), "--workers", "1"]) == 0
    text = capsys.readouterr().out
    table = pd.read_csv(out, index_col="design")
    assert len(table) == 8 and list(table.columns[:2]) == ["controller.eta", "robot.mass"]
    assert f"sweep {sweep}: 8 designs (grid 4 × 2)" in text
    n_pass = int(table["pass"].sum())
    assert f"pass: {n_pass} of 8 designs" in text
    best = table["area"].idxmax()
    assert f"largest area: {table.loc[best, 'area']:.6g} (design {best}:" in text
    assert f"wrote {out}" in text


def test_quiet_prints_nothing(tmp_path, capsys):
    assert main(["sweep", str(sweep_file(tmp_path, GRID)), "-o", str(tmp_path / "o.csv"),
                 "--workers", "1", "-q"]) == 0
    assert capsys.readouterr().out == ""


@pytest.mark.parametrize(("body", "message"), [
    ('[grid]\n"robot.mass" = [1.0]\n[sample]\nn = 2\n',
     r"expected exactly one of \[grid\] and \[sample\], got both"),
    ("metrics = ['area']\n", r"expected exactly one of \[grid\] and \[sample\], got neither"),
    ('colour = 1\n[grid]\n"robot.mass" = [1.0]\n', r"unknown key 'colour'; expected one of"),
    ('metrics = ["volume"]\n[grid]\n"robot.mass" = [1.0]\n',
     r"metrics must be names from area, .*got 'volume'"),
    ('method = "best"\n[grid]\n"robot.mass" = [1.0]\n',
     r"method must be one of paper, tight, phase, got 'best'"),
    ('[grid]\n"robot.mass" = []\n', r"grid\.'robot\.mass' must be a non-empty list"),
    ('[grid]\n"robot.mass" = 3.0\n', r"grid\.'robot\.mass' must be a list of values or"),
    ('[grid]\n"robot.mass" = { from = 1.0, to = 2.0 }\n', r"missing 'num'"),
    ('[grid]\n"robot.mass" = { from = 1.0, to = 2.0, num = 0 }\n',
     r"num must be an integer in \[1, 1000000\], got 0"),
    ('[grid]\n"robot.mass" = { from = -1.0, to = 2.0, num = 3, spacing = "log" }\n',
     r"a log spacing needs positive ends"),
    ('[grid]\n"robot.mass" = { from = 1.0, to = 2.0, num = 3, spacing = "cubic" }\n',
     r"spacing must be one of linear, log, got 'cubic'"),
    ("[sample]\nn = 0\n", r"sample\.n must be an integer in \[1, 10000000\], got 0"),
    ('[sample]\nn = 5\nmethod = "sobol"\n[sample.ranges]\n"robot.mass" = [1.0, 2.0]\n',
     r"sample\.method must be one of latin_hypercube, uniform, got 'sobol'"),
    ('[sample]\nn = 5\n[sample.ranges]\n"robot.mass" = [2.0, 1.0]\n',
     r"must be a range with low < high"),
    ("[sample]\nn = 5\n", r"sample\.ranges must be a table of dotted problem paths"),
    ('chunk_size = 0\n[grid]\n"robot.mass" = [1.0]\n',
     r"chunk_size must be an integer in \[1, 100000\], got 0"),
    ('[grid]\n"robot.colour" = [1.0]\n', r"parameter 'robot\.colour'"),
    ('[grid]\n"robot.mass" = [1.0]\n[validate]\nrays = 2\n',
     r"validate\.rays must be 0 \(no simulated-safe area\) or at least 8, got 2"),
    ('[grid]\n"robot.mass" = [1.0]\n[validate]\npolicies = ["wobble"]\n',
     r"validate\.policies: .*wobble"),
    ('[grid]\n"robot.mass" = [1.0]\n[validate]\nhow = 1\n',
     r"validate: unknown key 'how'; expected designs"),
    ('[grid]\nchunk_size = 3\n', r"grid must be dotted problem paths as keys, .*'chunk_size'"),
    ('[grid]\n"robot.mass" = ["heavy", 10.0]\n', r"must be values of one kind"),
    ('[grid]\n"robot.mass" = [nan, 10.0]\n',
     r"must be finite numbers, strings or lists of finite numbers, got nan"),
    ('[grid]\n"robot.mass" = [true]\n', r"finite numbers, strings or lists .*got true"),
    ('[grid]\n"requirements.region" = [{ box = [[0.0, 1.0], [0.0, 1.0]] }]\n',
     r"finite numbers, strings or lists of finite numbers, got a table"),
    ('[grid]\n"disturbance.force" = [[1.0, 1.0, 0.0]]\n"disturbance.force[0]" = [2.0]\n',
     r"parameters 'disturbance\.force' and 'disturbance\.force\[0\]' both set"),
    ('[grid]\n"controller.eta[0]" = [0.3]\n"controller.eta" = [0.1]\n',
     r"both set controller\.eta; vary each field once"),
    ('[grid]\n"robot.mass" = { from = 1.0, to = 2.0, num = 100000 }\n'
     '"controller.eta" = { from = 0.1, to = 0.2, num = 1000 }\n',
     r"grid: at most 1e\+07 designs, got 100000 × 1000"),
    ('[grid]\n"robot.mass[0]" = [1.0]\n', r"robot\.mass is not a vector"),
    ("[grid\n", r"not a valid TOML sweep file"),
])
def test_a_bad_sweep_file_is_refused_naming_the_field(tmp_path, capsys, body, message):
    path = sweep_file(tmp_path, body)
    with pytest.raises(ProblemError, match=message):
        sweep = load_sweep(path)
        run_sweep(sweep)
    out = tmp_path / "out.csv"
    assert main(["sweep", str(path), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {path}") and "Traceback" not in err
    assert not out.exists()


def test_a_missing_problem_file_is_refused(tmp_path):
    path = sweep_file(tmp_path, '[grid]\n"robot.mass" = [1.0]\n', problem=tmp_path / "no.toml")
    with pytest.raises(ProblemError, match=r"problem: cannot read .*no\.toml"):
        load_sweep(path)
    with pytest.raises(ProblemError, match=r"cannot read the sweep file"):
        load_sweep(tmp_path / "absent.toml")


def test_outputs_are_refused_before_computing(tmp_path, capsys):
    sweep = str(sweep_file(tmp_path, GRID))
    assert main(["sweep", sweep, "-o", str(tmp_path / "out.xlsx")]) == 2
    assert "expected a file name ending in .csv or .parquet" in capsys.readouterr().err
    assert main(["sweep", sweep, "-o", str(tmp_path)]) == 2
    assert main(["sweep", sweep, "-o", str(tmp_path / "o.csv"), "--workers", "0"]) == 2
    assert "expected a whole number of workers" in capsys.readouterr().err
    assert main(["sweep", sweep, "-o", str(tmp_path / "o.csv"), "--scheduler", "x"]) == 2
    assert "--scheduler: expected local:N or tcp://HOST:PORT, got 'x'" in \
        capsys.readouterr().err


# --------------------------------------------------------------------------- plots


def test_a_one_parameter_sweep_draws_a_line_per_metric(tmp_path):
    body = 'metrics = ["area", "pass"]\n[grid]\n"robot.mass" = [8.0, 11.68, 15.0]\n'
    result = run_sweep(load_sweep(sweep_file(tmp_path, body)))
    figures = sweep_figures(result)
    assert list(figures) == ["area"]
    line = figures["area"].axes[0].lines[0]
    assert list(line.get_xdata()) == [8.0, 11.68, 15.0]
    assert line.get_ydata()[1] == pytest.approx(printed_area(0.1, 3.0, MASS), rel=1e-9)


def test_a_grid_of_two_draws_heat_maps_with_the_pass_boundary(tmp_path):
    body = """metrics = ["area", "pass"]
[grid]
"controller.eta" = { from = 0.05, to = 0.5, num = 4 }
"disturbance.force[0]" = [0.5, 3.0, 6.0]
"""
    result = run_sweep(load_sweep(sweep_file(tmp_path, body)))
    assert 0 < result.table["pass"].sum() < len(result.table)
    ax = sweep_figures(result)["area"].axes[0]
    assert "pass boundary" in ax.get_title()
    written = write_plots(result, tmp_path / "plots")
    assert sorted(p.name for p in written) == ["area.png", "area.svg"]
    assert all(p.stat().st_size > 1000 for p in written)


def test_a_sample_draws_a_scatter_matrix(tmp_path):
    body = """metrics = ["certified"]
[sample]
n = 12
[sample.ranges]
"controller.eta" = [0.05, 0.5]
"disturbance.force[0]" = [0.5, 6.0]
"""
    result = run_sweep(load_sweep(sweep_file(tmp_path, body)))
    figures = sweep_figures(result)
    assert list(figures) == ["parameters"] and len(figures["parameters"].axes) == 4
    assert main(["sweep", str(result.sweep.path), "-o", str(tmp_path / "s.csv"), "-q",
                 "--workers", "1", "--plot", str(tmp_path / "p")]) == 0
    assert (tmp_path / "p" / "parameters.svg").exists()


# --------------------------------------------------------------------------- validation


def test_validation_simulates_certified_set_points_without_a_failure(tmp_path, capsys):
    body = """metrics = ["area"]
method = "phase"
[grid]
"controller.eta" = [0.05, 0.1, 0.2]
[validate]
designs = 2
set_points = 12
rays = 8
"""
    path = sweep_file(tmp_path, body)
    assert main(["sweep", str(path), "-o", str(tmp_path / "v.csv"), "--workers", "1"]) == 0
    assert "validation: 2 designs simulated at 24 certified set-points, 0 failures" in \
        capsys.readouterr().out
    table = pd.read_csv(tmp_path / "v.csv", index_col="design")
    assert list(table["sim_points"].isna()) == [False, True, False]     # the ends, spread
    assert (table["sim_failures"].dropna() == 0).all()
    # phase at Table I is the simulated-safe set (an 8-ray polygon inside the true one)
    assert table["sim_safe_ratio"].dropna().between(0.95, 1.15).all()


# --------------------------------------------------------------------------- interruptions


def test_ctrl_c_keeps_the_finished_chunks_and_says_how_to_go_on(tmp_path, capsys, monkeypatch):
    sweep = sweep_file(tmp_path, "chunk_size = 2\n" + GRID)
    out = tmp_path / "out.csv"
    real = SerialEngine.run

    def interrupted(self, problem, chunks, metrics, method):
        for i, result in enumerate(real(self, problem, chunks, metrics, method)):
            if i == 2:
                raise KeyboardInterrupt
            yield result

    monkeypatch.setattr(SerialEngine, "run", interrupted)
    assert main(["sweep", str(sweep), "-o", str(out), "--workers", "1", "-q"]) == 130
    err = capsys.readouterr().err
    assert "interrupted; finished chunks are kept beside" in err and "Traceback" not in err
    assert not out.exists()
    assert len(list((tmp_path / "out.csv.parts").glob("chunk-*.pkl"))) == 2
    monkeypatch.undo()
    assert main(["sweep", str(sweep), "-o", str(out), "--workers", "1", "--resume"]) == 0
    assert "computed 2 of 4 chunks" in capsys.readouterr().out


def test_a_damaged_checkpoint_is_computed_again(tmp_path):
    sweep = load_sweep(sweep_file(tmp_path, "chunk_size = 2\n" + GRID))
    out = tmp_path / "out.csv"
    from certify.sweep.checkpoint import Checkpoints, checkpoint_key

    store, _ = Checkpoints.open(out, checkpoint_key(sweep.digest, sweep.chunk, sweep.size),
                                resume=False)
    store.path(1).write_bytes(b"not a pickle")
    clean = run_sweep(sweep).table
    store.save(0, clean.iloc[2:4])                   # another chunk's designs
    result = run_sweep(sweep, out, resume=True)
    assert result.reused == 0 and len(result.notes) == 2
    assert all("computed again" in note for note in result.notes)
    pd.testing.assert_frame_equal(pd.read_csv(out, index_col="design"),
                                  pd.read_csv(_csv(clean, tmp_path), index_col="design"))


def _csv(table: pd.DataFrame, folder: Path) -> Path:
    path = folder / "reference.csv"
    table.to_csv(path)
    return path


def test_a_parts_path_that_is_not_a_checkpoint_folder_is_never_removed(tmp_path, capsys):
    sweep = str(sweep_file(tmp_path, GRID))
    (tmp_path / "a.csv.parts").write_text("mine")
    assert main(["sweep", sweep, "-o", str(tmp_path / "a.csv")]) == 2
    (tmp_path / "b.csv.parts").mkdir()
    (tmp_path / "b.csv.parts" / "notes.txt").write_text("mine")
    assert main(["sweep", sweep, "-o", str(tmp_path / "b.csv"), "--resume"]) == 2
    assert "is not a certify checkpoint folder" in capsys.readouterr().err
    assert (tmp_path / "a.csv.parts").read_text() == "mine"
    assert (tmp_path / "b.csv.parts" / "notes.txt").exists()


def test_a_scheduler_that_cannot_be_reached_leaves_nothing_behind(tmp_path, capsys):
    sweep = str(sweep_file(tmp_path, GRID))
    assert main(["sweep", sweep, "-o", str(tmp_path / "o.csv"), "--scheduler",
                 "tcp://127.0.0.1:9"]) == 2
    assert "cannot connect" in capsys.readouterr().err
    assert not (tmp_path / "o.csv.parts").exists() and not (tmp_path / "o.csv").exists()


# --------------------------------------------------------------------------- summaries


def test_no_requirement_means_pass_is_not_applicable(tmp_path, capsys, write_toml):
    from certify.overrides import problem_document

    doc = problem_document(load_problem(F3))
    doc["requirements"] = {}
    bare = write_toml(doc, "bare.toml")
    sweep = sweep_file(tmp_path, 'metrics = ["area", "certified", "pass"]\n[grid]\n'
                       '"robot.mass" = [10.0, 11.0]\n', problem=bare)
    assert main(["sweep", str(sweep), "-o", str(tmp_path / "o.csv"), "--workers", "1"]) == 0
    text = capsys.readouterr().out
    assert "pass: not applicable (the problem sets no requirement)" in text
    assert "certified:" not in text and "pass: 2 of 2" not in text


def test_a_ceiling_is_a_lower_bound_not_the_largest_value():
    from certify.batch import evaluate

    x = load_problem(shipped("acc2004-table1-x-F0"))
    table = evaluate(x, {"robot.mass": [1e6], "robot.gravity": [1000.0]}, ["max_disturbance"])
    assert table.loc[0, "max_disturbance_status"] == "lower_bound"
    assert table.loc[0, "max_disturbance"] == 1e7          # the search's ceiling


def test_an_unbounded_design_is_not_simulated(tmp_path):
    body = """metrics = ["area"]
[grid]
"robot.mass" = [11.0, 12.0]
[validate]
designs = 2
set_points = 5
rays = 0
"""
    sweep = load_sweep(sweep_file(tmp_path, body, problem=shipped("acc2004-table1-z-F3")))
    table = run_sweep(sweep).table
    assert table["area_status"].eq("unbounded").all()
    assert table["sim_points"].isna().all() and table["sim_failures"].isna().all()
