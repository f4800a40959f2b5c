"""The scale-up benchmark: options, CSV files and resume, and real runs on Dask clusters.

The cluster tests run the real planners on the smallest problems (sizes 1
and 2) on an embedded cluster of two workers, on an external cluster started
here with Dask's own `dask scheduler` / `dask worker` commands, and with a job
that kills its own worker on its first attempt.
"""
import csv
import functools
import os
import signal
import subprocess
import sys
from pathlib import Path

import cloudpickle
import dask
import distributed  # noqa: F401  (loads its config defaults before any dask.config.set below)
import pytest

from farmbot_rosplan.bench import plots, scaleup
from farmbot_rosplan.bench.scaleup import (BenchConfig, BenchmarkError, Job, JobOutcome, PlanRow, ResultStore,
                                           RunRow, dask_client, outcome_from_result, parse_planners, parse_sizes,
                                           run_benchmark, run_job)
from farmbot_rosplan.cli import bench_planners
from farmbot_rosplan.pddl.plan import Plan, PlanAction
from farmbot_rosplan.planners import FoundPlan, PlanResult, PlanStatus, Validation
from farmbot_rosplan.procs import free_port, stop_process_group

SRC = Path(scaleup.__file__).resolve().parents[2]
DASK = str(Path(sys.executable).parent / "dask")  # Dask's own command, from the same environment
# The kill-once job below is defined here: ship it to the workers by value.
cloudpickle.register_pickle_by_value(sys.modules[__name__])


# -- options -------------------------------------------------------------------------------


def test_sizes_take_lists_and_ranges():
    assert parse_sizes("1-5") == (1, 2, 3, 4, 5)
    assert parse_sizes("15,50,100") == (15, 50, 100)
    assert parse_sizes("3, 1-2,3") == (1, 2, 3)
    assert parse_sizes("1-100") == tuple(range(1, 101))


@pytest.mark.parametrize("text", ["", "0", "5-2", "a", "1-", "1..4"])
def test_bad_sizes_are_refused_naming_the_part(text):
    with pytest.raises(BenchmarkError, match="--sizes"):
        parse_sizes(text)


def test_planners_get_the_thesis_domains_unless_told():
    assert parse_planners("ff,bfws,lama,dual-bfws") == (
        ("ff", "classical"), ("bfws", "classical"), ("lama", "cost"), ("dual-bfws", "cost"))
    assert parse_planners("lama-first:classical, LAMA") == (("lama-first", "classical"), ("lama", "cost"))
    with pytest.raises(BenchmarkError, match="unknown planner 'fd'"):
        parse_planners("ff,fd")
    with pytest.raises(BenchmarkError, match="unknown domain 'temporal'"):
        parse_planners("lama:temporal")


def test_thesis_defaults_and_the_quick_profile():
    parser = bench_planners.build_parser()
    full = bench_planners.config_from(parser.parse_args([]))
    assert full.sizes == tuple(range(1, 101)) and full.repetitions == 10
    assert full.layouts == ("block", "row") and full.time_limit == 90
    assert [p for p, _ in full.planners] == ["ff", "bfws", "lama", "dual-bfws"]
    assert len(full.jobs()) == 100 * 10 * 2 * 4
    quick = bench_planners.config_from(parser.parse_args(["--quick", "--repetitions", "1", "--layout", "row"]))
    assert quick.repetitions == 1 and quick.layouts == ("row",)
    assert quick.sizes == parse_sizes(bench_planners.QUICK.sizes) and quick.time_limit == bench_planners.QUICK.time_limit


def test_jobs_give_anytime_planners_their_own_limit_and_come_repetition_by_repetition():
    config = BenchConfig((("ff", "classical"), ("lama", "cost")), (1, 2), ("block",), 2, 7.0, 3.0)
    jobs = config.jobs()
    assert len(jobs) == 8
    assert {(j.planner, j.time_limit) for j in jobs} == {("ff", 3.0), ("lama", 7.0)}
    assert [j.repetition for j in jobs] == [0, 0, 0, 0, 1, 1, 1, 1]
    with pytest.raises(BenchmarkError, match="repetitions"):
        BenchConfig((("ff", "classical"),), (1,), ("block",), 0, 1.0, 1.0)
    with pytest.raises(BenchmarkError, match="layout"):
        Job("ff", "classical", "spiral", 1, 0, 1.0)


# -- rows and files ---------------------------------------------------------------------------


def found(time, cost, n_actions, valid=True):
    plan = Plan(tuple(PlanAction("move", ("home", f"p{i}")) for i in range(n_actions)))
    return FoundPlan(plan, time, Validation(valid, cost, "ok" if valid else "bad"), cost if valid else None, cost)


def test_outcome_takes_the_first_plan_and_the_best_valid_one():
    job = Job("lama", "cost", "block", 3, 1, 10.0)
    result = PlanResult("lama", PlanStatus.SOLVED, (found(0.5, 12.0, 9), found(1.5, 9.0, 8), found(2.0, 8.0, 8, False)),
                        -15, 10.0, "stopped at the time limit")
    outcome = outcome_from_result(job, result, "tcp://127.0.0.1:1")
    run = outcome.run
    assert run.key == ("lama", "cost", "block", 3, 1)
    assert (run.status, run.exit_code, run.n_plans) == ("solved", -15, 3)
    assert (run.time_first, run.cost_first, run.length_first) == (0.5, 12.0, 9)
    assert (run.time_last, run.cost_last, run.length_last, run.val_valid) == (1.5, 9.0, 8, True)
    assert [(p.index, p.cost, p.valid) for p in outcome.plans] == [(0, 12.0, True), (1, 9.0, True), (2, 8.0, False)]


def test_outcome_when_val_rejects_every_plan():
    job = Job("ff", "classical", "block", 3, 0, 10.0)
    result = PlanResult("ff", PlanStatus.SOLVED, (found(0.5, 12.0, 9, False), found(0.7, 11.0, 9, False)),
                        0, 1.0, "VAL rejected 2 of 2 plan(s)")
    run = outcome_from_result(job, result).run
    assert (run.val_valid, run.time_last, run.cost_last, run.n_plans) == (False, 0.7, 11.0, 2)


def test_outcome_of_a_run_without_plans():
    job = Job("ff", "classical", "row", 2, 0, 5.0)
    result = PlanResult("ff", PlanStatus.TIMEOUT, (), -15, 5.0, "ff: no plan within the time limit of 5 s")
    run = outcome_from_result(job, result).run
    assert (run.status, run.n_plans, run.time_first, run.cost_last, run.val_valid) == ("timeout", 0, None, None, None)
    assert run.message == "ff: no plan within the time limit of 5 s"


def outcome(planner, size, rep, n_plans=1, message=""):
    job = Job(planner, "cost", "block", size, rep, 5.0)
    plans = tuple(found(0.1 * (i + 1), 10.0 - i, 4) for i in range(n_plans))
    return outcome_from_result(job, PlanResult(planner, PlanStatus.SOLVED, plans, 0, 1.0, message))


def test_store_round_trip_keeps_every_value(tmp_path):
    store = ResultStore(tmp_path / "out")
    a, b = outcome("lama", 1, 0, 2, message='a, "quoted"\nmessage'), outcome("lama", 2, 0)
    store.append(a)
    store.append(b)
    runs = store.runs()
    assert runs[0] == RunRow(**{**a.run.__dict__, "message": 'a, "quoted" message'})
    assert runs[1] == b.run
    assert store.plans() == list(a.plans + b.plans)
    with open(store.runs_path, newline="") as handle:
        assert tuple(next(csv.reader(handle))) == RunRow.columns()
    with open(store.plans_path, newline="") as handle:
        assert tuple(next(csv.reader(handle))) == PlanRow.columns() == (
            "planner", "domain", "layout", "size", "repetition", "index", "time", "cost", "length", "valid")


def test_prepare_drops_plans_of_unrecorded_runs_and_the_runs_to_redo(tmp_path):
    store = ResultStore(tmp_path)
    for o in (outcome("lama", 1, 0, 2), outcome("lama", 2, 0, 3), outcome("lama", 3, 0, 1)):
        store.append(o)
    # an interruption between the two writes: plans without their run
    ResultStore._append(store.plans_path, PlanRow, outcome("lama", 4, 0, 2).plans)
    kept = store.prepare(rerun=[("lama", "cost", "block", 2, 0)])
    assert sorted(k[3] for k in kept) == [1, 3]
    assert [(p.size, p.index) for p in store.plans()] == [(1, 0), (1, 1), (3, 0)]
    assert [r.size for r in store.runs()] == [1, 3]


def test_a_rerun_row_supersedes_the_old_one(tmp_path):
    store = ResultStore(tmp_path)
    job = Job("lama", "cost", "block", 1, 0, 5.0)
    store.append(scaleup.failed_outcome(job, "job failed: OSError: boom"))
    store.append(outcome("lama", 1, 0))
    store.append(outcome("lama", 2, 0))
    assert [(r.size, r.status) for r in store.runs()] == [(1, "solved"), (2, "solved")]


def test_a_damaged_csv_is_reported_with_file_and_line(tmp_path):
    store = ResultStore(tmp_path)
    store.append(outcome("lama", 1, 0))
    store.append(outcome("lama", 2, 0))
    text = store.runs_path.read_text().splitlines()
    text[2] = text[2].replace(",5.0,", ",five,", 1)
    store.runs_path.write_text("\n".join(text) + "\n")
    with pytest.raises(BenchmarkError, match=r"runs\.csv:3: column 'time_limit'"):
        store.runs()
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "runs.csv").write_text("planner,size\nff,1\n")
    with pytest.raises(BenchmarkError, match="missing columns"):
        ResultStore(tmp_path / "x").runs()


# -- real runs on Dask -------------------------------------------------------------------------

TINY = ["--sizes", "1,2", "--repetitions", "1", "--time-limit", "5", "--classical-time-limit", "60",
        "--no-progress"]


# Generous bounds on the cluster tests: a hang fails the test instead of blocking the suite.
CLUSTER_TIMEOUT = pytest.mark.timeout(900)


@pytest.fixture(scope="module")
def local_bench(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    argv = TINY + ["--planners", "ff,bfws,lama,dual-bfws", "--layout", "both", "--workers", "2", "--out", str(out)]
    code = bench_planners.main(argv)
    return out, argv, code


def read_csv(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


@CLUSTER_TIMEOUT
def test_local_cluster_run_writes_one_row_per_run(local_bench):
    out, _, code = local_bench
    assert code == 0
    rows = read_csv(out / "runs.csv")
    assert tuple(rows[0]) == RunRow.columns()
    for column in ("planner", "domain", "layout", "size", "repetition", "status", "exit_code", "time_first",
                   "time_last", "n_plans", "cost_first", "cost_last", "length_first", "length_last", "val_valid",
                   "wall_time", "message"):
        assert column in rows[0]
    keys = {(r["planner"], r["domain"], r["layout"], r["size"]) for r in rows}
    assert len(rows) == len(keys) == 16
    assert {(r["planner"], r["domain"]) for r in rows} == {
        ("ff", "classical"), ("bfws", "classical"), ("lama", "cost"), ("dual-bfws", "cost")}
    assert all(r["status"] == "solved" and r["val_valid"] == "true" for r in rows), rows
    assert all(r["worker"].startswith("tcp://127.0.0.1:") for r in rows)


def test_plans_csv_matches_the_runs(local_bench):
    out, _, _ = local_bench
    store = ResultStore(out)
    plan_rows = store.plans()
    for run in store.runs():
        mine = sorted((p for p in plan_rows if p.key == run.key), key=lambda p: p.index)
        assert len(mine) == run.n_plans >= 1
        assert mine[0].time == run.time_first and mine[0].cost == run.cost_first
        assert run.cost_last == min(p.cost for p in mine)
        # costs are move distances on both domains: a tool pick-up and a move to each plant at least
        assert run.cost_last >= run.size + 1
        assert run.length_last >= 2 * run.size + 2  # move, pick up, then move + water for each plant


def test_every_plot_file_is_written(local_bench):
    out, _, _ = local_bench
    for stem in plots.FIGURES:
        for fmt in ("png", "svg"):
            assert (out / f"{stem}.{fmt}").stat().st_size > 0, stem


def test_a_second_run_adds_nothing_and_runs_nothing(local_bench, capsys, monkeypatch):
    out, argv, _ = local_bench
    before = ((out / "runs.csv").read_bytes(), (out / "plans.csv").read_bytes())

    def no_cluster(*args, **kwargs):
        raise AssertionError("a cluster was started although every run is recorded")

    monkeypatch.setattr(bench_planners, "dask_client", no_cluster)
    assert bench_planners.main(argv + ["--no-plots"]) == 0
    assert "ran 0, skipped 16 already in runs.csv" in capsys.readouterr().out
    assert ((out / "runs.csv").read_bytes(), (out / "plans.csv").read_bytes()) == before


@CLUSTER_TIMEOUT
def test_an_interrupted_run_resumes_with_the_missing_runs_only(local_bench, tmp_path, capsys):
    out, argv, _ = local_bench
    copy = tmp_path / "copy"
    copy.mkdir()
    rows = read_csv(out / "runs.csv")
    kept = [r for r in rows if r["planner"] != "ff"]  # as if the ff runs had not finished
    with open(copy / "runs.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(kept)
    (copy / "plans.csv").write_bytes((out / "plans.csv").read_bytes())  # their plans were written already
    argv = [a if a != str(out) else str(copy) for a in argv]
    assert bench_planners.main(argv + ["--no-plots"]) == 0
    assert "ran 4, skipped 12" in capsys.readouterr().out
    store = ResultStore(copy)
    runs = store.runs()
    assert len(runs) == 16 and sum(r.planner == "ff" for r in runs) == 4
    assert len(store.plans()) == sum(r.n_plans for r in runs)  # no duplicated plans of the redone runs


def stop(proc):
    """Stop a process this test started (and its nanny's children: its own session)."""
    stop_process_group(proc, signal.SIGTERM, timeout=30)


@pytest.fixture
def external_cluster(tmp_path):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))
    logs = tmp_path / "logs"
    logs.mkdir()
    procs = []
    try:
        procs.append(subprocess.Popen(
            [DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            env=env, stdout=open(logs / "scheduler.log", "wb"), stderr=subprocess.STDOUT, start_new_session=True))
        for i in range(2):
            procs.append(subprocess.Popen(
                [DASK, "worker", address, "--nthreads", "1", "--host", "127.0.0.1",
                 "--no-dashboard", "--name", f"external-{i}"],
                env=env, stdout=open(logs / f"worker{i}.log", "wb"), stderr=subprocess.STDOUT,
                start_new_session=True))
        from distributed import Client

        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=120)
            workers = set(client.scheduler_info()["workers"])
        yield address, workers
    finally:
        for proc in reversed(procs):
            stop(proc)


@CLUSTER_TIMEOUT
def test_external_scheduler_started_with_dask_commands(external_cluster, tmp_path, capsys):
    address, workers = external_cluster
    out = tmp_path / "ext"
    argv = TINY + ["--planners", "ff,lama-first", "--layout", "block", "--repetitions", "2",
                   "--scheduler", address, "--out", str(out), "--no-plots"]
    assert bench_planners.main(argv) == 0
    assert f"on {address}" in capsys.readouterr().out
    runs = ResultStore(out).runs()
    assert len(runs) == 2 * 2 * 2
    assert all(r.status == "solved" and r.val_valid for r in runs)
    assert {r.worker for r in runs} <= workers  # run by the external workers, not in this process
    assert bench_planners.main(argv) == 0
    assert "ran 0, skipped 8" in capsys.readouterr().out


# -- a worker that dies --------------------------------------------------------------------------


def kill_worker_once(marker: str, victim: tuple, job: Job) -> JobOutcome:
    """Run ``job``, but on the first attempt at ``victim`` kill this worker process instead."""
    if job.key == tuple(victim):
        try:
            fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            pass
        else:
            from distributed import get_worker

            os.write(fd, get_worker().address.encode())
            os.close(fd)
            os.kill(os.getpid(), signal.SIGKILL)
    return run_job(job)


def jobs_for_retry():
    return BenchConfig((("ff", "classical"),), (1, 2), ("block",), 2, 5.0, 60.0).jobs()


@CLUSTER_TIMEOUT
@pytest.mark.parametrize("allowed_failures, resubmitted", [(3, 0), (0, 1)])
def test_a_job_whose_worker_dies_is_retried(tmp_path, allowed_failures, resubmitted):
    """allowed-failures 3 (Dask's default): the scheduler reruns the job itself; 0: the scheduler gives
    up with KilledWorker at once, and the client resubmits it."""
    marker = tmp_path / "killed"
    victim = ("ff", "classical", "block", 2, 0)
    store = ResultStore(tmp_path / "out")
    with dask.config.set({"distributed.scheduler.allowed-failures": allowed_failures}):
        with dask_client(None, 2) as client:
            summary = run_benchmark(jobs_for_retry(), store, client, progress=False,
                                    job_fn=functools.partial(kill_worker_once, str(marker), victim))
            client.wait_for_workers(2, timeout=300)  # the nanny brings the dead worker back
    assert marker.exists(), "the victim job never ran"
    dead = marker.read_text()
    runs = {r.key: r for r in store.runs()}
    assert len(runs) == 4 and all(r.status == "solved" for r in runs.values())
    assert runs[victim].worker and runs[victim].worker != dead
    assert (summary.ran, summary.failed, summary.resubmitted) == (4, 0, resubmitted)


def test_plots_only_redraws_from_the_csvs(local_bench, capsys):
    out, _, _ = local_bench
    before = (out / "fig21_all_cost.png").stat().st_mtime_ns
    assert bench_planners.main(["--plots-only", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "fig21_all_cost.png fig21_all_cost.svg" in printed and "not drawn" not in printed
    assert (out / "fig21_all_cost.png").stat().st_mtime_ns >= before


@CLUSTER_TIMEOUT
def test_retry_errors_reruns_only_the_failed_runs(tmp_path, capsys):
    store = ResultStore(tmp_path)
    failed_job = Job("ff", "classical", "block", 1, 0, 60.0)
    store.append(scaleup.failed_outcome(failed_job, "job failed: OSError: disk full"))
    argv = TINY + ["--planners", "ff", "--layout", "block", "--out", str(tmp_path), "--no-plots"]
    argv[argv.index("--sizes") + 1] = "1"
    assert bench_planners.main(argv) == 0  # recorded, so skipped
    assert "ran 0, skipped 1" in capsys.readouterr().out
    assert bench_planners.main(argv + ["--retry-errors"]) == 0
    assert "ran 1, skipped 0" in capsys.readouterr().out
    runs = store.runs()
    assert len(runs) == 1 and runs[0].status == "solved" and runs[0].val_valid is True


@pytest.mark.parametrize("option, message", [(["--sizes", "0-3"], "--sizes"),
                                             (["--planners", "ff,metric-ff"], "unknown planner 'metric-ff'"),
                                             (["--repetitions", "0"], "repetitions")])
def test_bad_options_exit_2_with_one_line(tmp_path, capsys, option, message):
    assert bench_planners.main(option + ["--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bench_planners: ") and message in err and len(err.strip().splitlines()) == 1
