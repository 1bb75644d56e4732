"""Q table sweeps on Dask (issue 12, part 2): ``flutter-core qtable … --workers N`` (a local
cluster), ``--scheduler ADDRESS`` (an existing one: here a real ``dask scheduler`` and two
``dask worker`` processes on loopback), several wings in one call, a worker killed in the
middle of a sweep, a worker that raises.

The reference of every table is the serial build in this process (the path the bundled
table and the flutter tests are checked on): a sweep must give the same table, bit for bit
(the same content hash), whichever way its rows were computed.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from solver_core.cli import main as cli_main

REPO = Path(__file__).resolve().parent.parent
ALUMINIUM = REPO / "config/wings/ha145_aluminium.yaml"
MAGNESIUM = REPO / "config/wings/ha145_magnesium.yaml"
# a coarse direct-BEM mesh and few points: rows of a fraction of a second each
GRID = ["--mach", "1.2", "1.3", "1.4", "1.5", "1.6", "1.7", "--k", "0", "0.1", "0.3",
        "--aero-mesh", "4", "6", "--modes", "4"]

pytestmark = pytest.mark.slow


def _hash(path) -> str:
    from solver_core.tables import load_table

    return load_table(path).content_hash


def _qtable(*args) -> int:
    return cli_main(["qtable", *map(str, args), "--quiet"])


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The serial tables (reference): direct BEM of both wings, piston theory of one."""
    out = tmp_path_factory.mktemp("serial")
    assert _qtable(ALUMINIUM, *GRID, "-o", out / "ha145_aluminium.npz") == 0
    assert _qtable(MAGNESIUM, *GRID, "-o", out / "ha145_magnesium.npz") == 0
    assert _qtable(ALUMINIUM, *GRID, "--method", "piston", "-o", out / "piston.npz") == 0
    return {name: _hash(out / f"{name}.npz") for name in ("ha145_aluminium", "ha145_magnesium",
                                                           "piston")}


class _Cluster:
    """``dask scheduler`` and ``dask worker`` command lines as processes on loopback."""

    def __init__(self, tmp: Path, n_workers: int):
        self.env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [str(REPO)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
        self.file = tmp / "scheduler.json"
        self.logs = tmp
        dask = [sys.executable, "-m", "dask"]
        self.scheduler = self._start(dask + ["scheduler", "--host", "127.0.0.1", "--port", "0",
                                             "--no-dashboard", "--scheduler-file",
                                             str(self.file)], "scheduler")
        end = time.monotonic() + 60.0
        while not self.file.is_file() and time.monotonic() < end:
            time.sleep(0.1)
        assert self.file.is_file(), self.log("scheduler")
        self.address = json.loads(self.file.read_text())["address"]
        # --no-nanny: each worker is one process, so killing its PID kills the worker
        self.workers = [self._start(dask + ["worker", "--scheduler-file", str(self.file),
                                            "--nthreads", "1", "--no-nanny", "--no-dashboard",
                                            "--name", f"w{i}"], f"worker{i}")
                        for i in range(n_workers)]
        from distributed import Client

        self.client = Client(self.address, timeout="60s")
        self.client.wait_for_workers(n_workers, timeout=120)

    def _start(self, cmd, name):
        log = open(self.logs / f"{name}.log", "w")
        return subprocess.Popen(cmd, env=self.env, stdin=subprocess.DEVNULL, stdout=log,
                                stderr=subprocess.STDOUT)

    def log(self, name) -> str:
        return (self.logs / f"{name}.log").read_text(errors="replace")[-3000:]

    def worker_pids(self) -> dict:
        """Worker address -> PID, as each worker reports it."""
        return self.client.run(os.getpid)

    def close(self):
        self.client.close()
        for proc in self.workers + [self.scheduler]:
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
        for proc in self.workers + [self.scheduler]:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


@pytest.fixture
def remote(tmp_path):
    made = []

    def start(n_workers=2):
        made.append(_Cluster(tmp_path, n_workers))
        return made[-1]

    yield start
    for cluster in made:
        cluster.close()


def test_local_cluster_builds_the_serial_tables(serial, tmp_path):
    """--workers 2: both wings in one call, one table each in DIR/, identical to serial;
    piston theory (k by k on the worker) too."""
    out = tmp_path / "tables"
    out.mkdir()
    assert _qtable(ALUMINIUM, MAGNESIUM, *GRID, "--workers", "2", "-o", f"{out}/") == 0
    assert sorted(p.name for p in out.iterdir()) == ["ha145_aluminium.npz", "ha145_magnesium.npz"]
    for name in ("ha145_aluminium", "ha145_magnesium"):
        assert _hash(out / f"{name}.npz") == serial[name]
    assert _qtable(ALUMINIUM, *GRID, "--method", "piston", "--workers", "2",
                   "-o", tmp_path / "piston.npz") == 0
    assert _hash(tmp_path / "piston.npz") == serial["piston"]


def test_serial_several_wings_into_a_directory(serial, tmp_path):
    assert _qtable(ALUMINIUM, MAGNESIUM, *GRID, "-o", f"{tmp_path}/") == 0
    for name in ("ha145_aluminium", "ha145_magnesium"):
        assert _hash(tmp_path / f"{name}.npz") == serial[name]


def test_existing_cluster_of_dask_command_lines(serial, remote, tmp_path):
    """A real scheduler and two workers, separate processes started by the `dask`
    command lines; the table built through --scheduler equals the serial one, and both
    workers computed rows."""
    cluster = remote(2)
    out = tmp_path / "remote.npz"
    assert _qtable(ALUMINIUM, *GRID, "--scheduler", cluster.address, "-o", out) == 0
    assert _hash(out) == serial["ha145_aluminium"]
    executed = cluster.client.run(lambda dask_worker: dask_worker.state.executed_count)
    assert len(executed) == 2 and sum(executed.values()) >= 6, executed
    assert all(n >= 1 for n in executed.values()), executed     # both took rows
    # the cluster stays up for the next user (a --scheduler run does not stop it)
    assert all(p.poll() is None for p in cluster.workers + [cluster.scheduler])


def test_a_worker_killed_mid_sweep_is_replaced_and_the_table_is_identical(serial, remote,
                                                                           tmp_path):
    """SIGKILL, by PID, of a worker that is computing a row, right after the first row
    came back: the scheduler reruns its task on the other worker and the table completes,
    identical to the serial one."""
    from solver_core.coupling.table_builder import plan_qtable
    from solver_core.coupling.table_sweep import sweep_rows
    from solver_core.structure.wing_model import wing_modes
    from solver_core.wing import load_wing

    cluster = remote(2)
    wing = load_wing(ALUMINIUM)
    plan = plan_qtable(wing, wing_modes(wing, 4), [1.2, 1.3, 1.4, 1.5, 1.6, 1.7], [0, 0.1, 0.3],
                       aero_options={"formulation": "direct", "n_chord": 4, "n_span": 6},
                       description=f"flutter-core qtable {ALUMINIUM}", label=ALUMINIUM.name)
    pids = cluster.worker_pids()
    killed = {}

    def kill_a_busy_worker(done, total, label, mach, elapsed):
        if killed:
            return
        processing = cluster.client.processing()
        busy = [addr for addr, keys in processing.items() if keys]
        assert busy, f"no worker busy after row {done} of {total}: {processing}"
        killed["address"], killed["tasks"] = busy[0], list(processing[busy[0]])
        os.kill(pids[busy[0]], signal.SIGKILL)

    rows = sweep_rows(cluster.client, [plan.job], [plan.mach], progress=kill_a_busy_worker)
    assert killed["tasks"], "the killed worker had no task"
    victim = [p for p in cluster.workers if p.pid == pids[killed["address"]]][0]
    assert victim.wait(timeout=10) == -signal.SIGKILL
    from solver_core.tables import save_table

    save_table(plan.table(rows[0]), tmp_path / "after_kill.npz")
    assert _hash(tmp_path / "after_kill.npz") == serial["ha145_aluminium"]


def test_a_row_that_raises_fails_the_call_naming_wing_and_mach(tmp_path, capsys):
    """Mach 1.05 on the 15° wing with the thickness correction: eq. 23's bracket refuses it
    on the worker. The call exits 2 with one line naming the wing, the Mach number and the
    worker's message, and writes no table (neither wing's)."""
    out = tmp_path / "tables"
    out.mkdir()
    code = _qtable(ALUMINIUM, MAGNESIUM, "--mach", "1.05", "1.3", "--k", "0", "0.2",
                   "--aero-mesh", "4", "6", "--modes", "3", "--workers", "2", "-o", f"{out}/")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1, err
    assert err[0].startswith("flutter-core qtable: error: wing ha145_")
    assert ", Mach 1.05: failed on a worker: thickness correction: normal Mach number" in err[0]
    assert list(out.iterdir()) == []


@pytest.mark.parametrize("args, message", [
    (["--workers", "0"], "--workers = 0: must be an integer between 1 and 256"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"], "give one of them"),
    (["--scheduler", "localhost"], "--scheduler = 'localhost': expected a scheduler address"),
    (["--scheduler", "tcp://127.0.0.1:99999"], "expected a scheduler address"),
])
def test_bad_cluster_options(args, message, tmp_path, capsys):
    code = _qtable(ALUMINIUM, *GRID, *args, "-o", tmp_path / "t.npz")
    err = capsys.readouterr().err.strip()
    assert code == 2 and message in err and len(err.splitlines()) == 1, err
    assert not (tmp_path / "t.npz").exists()


def test_no_scheduler_listening(tmp_path, capsys, monkeypatch):
    import socket

    from solver_core.coupling import table_sweep

    monkeypatch.setattr(table_sweep, "CONNECT_TIMEOUT_S", 3)
    with socket.socket() as s:          # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    code = _qtable(ALUMINIUM, *GRID, "--scheduler", f"tcp://127.0.0.1:{port}",
                   "-o", tmp_path / "t.npz")
    err = capsys.readouterr().err.strip()
    assert code == 2 and f"--scheduler = 'tcp://127.0.0.1:{port}': cannot connect within 3 s" in err
    assert len(err.splitlines()) == 1, err


@pytest.mark.parametrize("wings, output, message", [
    ([ALUMINIUM, MAGNESIUM], "t.npz", "2 wings make one table each: give a directory"),
    ([ALUMINIUM, ALUMINIUM], "out/", "would both write"),
])
def test_several_wings_need_a_directory_of_distinct_names(wings, output, message, tmp_path,
                                                          capsys):
    (tmp_path / "out").mkdir()
    code = _qtable(*wings, *GRID, "-o", f"{tmp_path}/{output}")
    err = capsys.readouterr().err.strip()
    assert code == 2 and message in err and len(err.splitlines()) == 1, err


def test_a_row_is_the_same_bits_whatever_the_process_blas_threads():
    """The bundled wing's own mesh, 10 modes: a Mach row computed in a process whose BLAS
    runs 2 threads equals the row of a process with 1 (a Dask worker starts with one);
    OpenBLAS alone gives 2e-16 apart at this size (measured), so MachRowJob.row forces one."""
    from threadpoolctl import threadpool_limits

    from solver_core.coupling.table_builder import plan_qtable
    from solver_core.structure.wing_model import wing_modes
    from solver_core.wing import load_wing

    wing = load_wing(ALUMINIUM)
    plan = plan_qtable(wing, wing_modes(wing, 10), [1.3], [0.0, 0.2])
    rows = {}
    for n in (1, 2):
        with threadpool_limits(limits=n, user_api="blas"):
            rows[n] = plan.job.row(1.3)
    assert (rows[1] == rows[2]).all()
