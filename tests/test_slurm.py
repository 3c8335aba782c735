"""Studies on a real batch scheduler: a single-node Slurm started for these tests
(tests/single_node_slurm.py), its workers submitted as batch jobs by dask-jobqueue's
SLURMCluster with the project's settings (tjhic_drake.studies.slurm), and the study
runner on its scheduler as ``scripts/study.py --scheduler`` runs it (warm workers).

* The same study on Slurm and on a LocalCluster gives the same rows: the same ids, and
  every metric equal to the last digit (a run is deterministic; only the timings
  differ).
* A worker's job cancelled with ``scancel`` mid-study gives its point a ``failed`` row
  at once (allowed-failures 0), the other points go on, and a resume with
  ``retry_failed`` completes the study with one row per point.

Skipped, with the reason, only where Slurm cannot be started here (its Debian packages
missing, or not root: scripts/install_test_packages.sh installs them).
"""

import os
import time
from pathlib import Path

import pytest
import yaml

from single_node_slurm import PARTITION, SingleNodeSlurm, unavailable
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.studies.results_table import load_results
from tjhic_drake.studies.runner import make_local_cluster, run_study, scheduler_retries
from tjhic_drake.studies.study_config import load_study

needs_slurm = pytest.mark.skipif(bool(unavailable()), reason=unavailable() or "")

#: columns that time the run (they differ between any two runs)
TIMING = ("wall", "cpu", "realtime", "rss")


@pytest.mark.parametrize("field, change", [
    ("--partition", {"partition": " "}), ("--jobs", {"jobs": 0}),
    ("--cores_per_job", {"cores_per_job": 0}), ("--port", {"port": 70000}),
    ("--walltime", {"walltime": "two hours"}), ("--walltime", {"walltime": "1:2:3:4"}),
    ("--memory", {"memory": "2"}), ("--memory", {"memory": "lots"}),
])
def test_each_wrong_slurm_option_is_refused_naming_it(field, change):
    """SlurmOptions.validate: one ConfigurationError naming the option (no Slurm
    needed); a right set passes."""
    from tjhic_drake.errors import ConfigurationError
    from tjhic_drake.studies.slurm import SlurmOptions

    SlurmOptions("debug").validate()
    with pytest.raises(ConfigurationError) as raised:
        SlurmOptions(**{"partition": "debug", **change}).validate()
    assert raised.value.field == field and field in str(raised.value)


@pytest.fixture(scope="module")
def slurm_cluster(tmp_path_factory):
    """(SingleNodeSlurm, SLURMCluster of 2 one-worker jobs), SLURM_CONF set for
    dask-jobqueue's sbatch calls; everything stopped afterwards."""
    from distributed import Client

    from tjhic_drake.studies.slurm import SlurmOptions, make_slurm_cluster

    slurm = SingleNodeSlurm(tmp_path_factory.mktemp("slurm")).start()
    previous = os.environ.get("SLURM_CONF")
    os.environ["SLURM_CONF"] = str(slurm.conf)
    try:
        cluster = make_slurm_cluster(SlurmOptions(
            PARTITION, jobs=2, port=0, host="127.0.0.1", walltime="00:30:00",
            log_directory=str(slurm.folder / "jobs")))
        with Client(cluster) as client:
            # both jobs' workers in, before any study: on a loaded machine the second
            # job's worker joined after a short study had run on the first alone (CI)
            client.wait_for_workers(2, timeout=180)
            yield slurm, cluster, client
        cluster.close()
    finally:
        if previous is None:
            os.environ.pop("SLURM_CONF", None)
        else:
            os.environ["SLURM_CONF"] = previous
        slurm.stop()


def write_study(folder: Path, durations) -> Path:
    """A study of the hold-home scenario, one point per simulated duration."""
    path = folder / "slurm.study.yaml"
    path.write_text(yaml.safe_dump({
        "base": {"scenario_file": str(DIAGRAMS_DIR / "hold_home.scenario.yaml"),
                 "overrides": {"visualization": {"enabled": False}}},
        "grid": {"simulation_duration": list(durations)}}))
    return path


@needs_slurm
def test_a_study_on_slurm_gives_the_rows_of_the_same_study_on_a_local_cluster(
        slurm_cluster, tmp_path):
    from distributed import Client

    _, _, client = slurm_cluster
    assert scheduler_retries(client) == 0          # the recipe's scheduler does not retry
    study = load_study(write_study(tmp_path, [0.3, 0.4, 0.5, 0.6]))
    on_slurm = run_study(study, tmp_path / "slurm", client, progress=False,
                         warm_workers=True)
    local = make_local_cluster(2)
    with Client(local) as local_client:
        run_study(study, tmp_path / "local", local_client, progress=False)
    local.close()
    assert on_slurm.ran == 4 and on_slurm.stats["workers"] == 2
    a = load_results(tmp_path / "slurm").set_index("id").sort_index()
    b = load_results(tmp_path / "local").set_index("id").sort_index()
    assert list(a.index) == sorted(p.id for p in study.points) == list(b.index)
    assert set(a["status"]) == {"completed"}
    compared = [c for c in a.columns if not any(word in c for word in TIMING)]
    assert "force_error_steady_max_N" in compared or "position_error_max_m" in compared
    for column in compared:                       # to the last digit (NaN where both are)
        left, right = a[column].tolist(), b[column].tolist()
        assert [str(x) for x in left] == [str(x) for x in right], column


@needs_slurm
def test_a_worker_job_cancelled_mid_study_fails_its_point_and_the_study_resumes(
        slurm_cluster, tmp_path):
    slurm, cluster, client = slurm_cluster
    study = load_study(write_study(tmp_path, [3.0, 3.1, 0.3, 0.4]))
    cancelled = {}

    def cancel_a_running_point(point_id, future):
        if cancelled:
            return
        # once a point runs, cancel the Slurm job of the worker running it
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            for address, keys in client.processing().items():
                if future.key in keys:
                    name = client.scheduler_info()["workers"][address]["name"]
                    job = cluster.workers[name].job_id
                    time.sleep(1.0)                   # inside its run
                    slurm.cancel(job)
                    cancelled.update(point=point_id, job=job)
                    return
            time.sleep(0.1)

    import threading

    watcher = []

    def on_submit(point_id, future):
        if not watcher:
            watcher.append(threading.Thread(target=cancel_a_running_point,
                                            args=(point_id, future), daemon=True))
            watcher[0].start()

    first = run_study(study, tmp_path / "out", client, progress=False,
                      on_submit=on_submit, warm_workers=True)
    watcher[0].join(5)
    assert cancelled, "no point was seen running"
    table = load_results(tmp_path / "out").set_index("id")
    assert first.ran == 4
    assert table.loc[cancelled["point"], "status"] == "failed"
    assert "worker" in table.loc[cancelled["point"], "reason"].lower()
    others = table.drop(cancelled["point"])
    assert set(others["status"]) == {"completed"}
    cluster.scale(jobs=2)                            # a job in place of the cancelled one
    resumed = run_study(study, tmp_path / "out", client, progress=False,
                        retry_failed=True, warm_workers=True)
    assert resumed.ran == 1
    table = load_results(tmp_path / "out")
    assert sorted(table["id"]) == sorted(p.id for p in study.points)
    assert set(table["status"]) == {"completed"}


@needs_slurm
def test_a_partition_slurm_does_not_have_is_one_line_naming_it(slurm_cluster):
    """scripts/slurm_cluster.py asks Slurm (sbatch --test-only) before it submits: a
    wrong partition is one line and exit 2, not a traceback per job and a scheduler
    that waits for workers that never come."""
    import subprocess
    import sys

    slurm, _, _ = slurm_cluster
    before = set(slurm.jobs())
    result = subprocess.run(
        [sys.executable, str(DIAGRAMS_DIR.parent / "scripts" / "slurm_cluster.py"),
         "--partition", "no_such_partition", "--port", "0", "--host", "127.0.0.1",
         "--log_directory", str(slurm.folder / "jobs")],
        env=slurm.env, capture_output=True, text=True, timeout=120, cwd=slurm.folder)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "partition" in lines[0]
    assert "Traceback" not in result.stderr and set(slurm.jobs()) <= before  # none submitted
