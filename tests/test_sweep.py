"""Executors and design-space sweeps: the same bits everywhere, resumable, refused cleanly."""
import json
import math

import numpy as np
import pytest

from antisway.simulation import metrics
from antisway.executors import (
    LocalExecutor,
    ProcessExecutor,
    chunks,
    make_executor,
    sample_rng,
)
from antisway.motion import TrapezoidalMove, shape
from antisway.plants import PendulumChain
from antisway.shapers import multimode
from antisway.simulation.simulate import simulate
from antisway.cranefile.sweep import COLUMNS, evaluate_point, parse_spec, run_sweep

SMALL = """
[crane]
rope_length = 6.0
[payload]
type = "slender"
length = 2.0
mass = 500.0
[hook]
mass = 100.0
[drive]
v_max = 0.8
a_max = 0.4
[controller]
sample_time = 0.01
[sweep]
rope = {min = 3.0, max = 9.0, count = 3}
payload = [1.0, 3.0]
travel = [2.0, 5.0]
shaper = ["none", "zvd"]
spread = [0.0, 0.1]
samples = 3
seed = 7
chunk = %d
window = 10.0
"""


def _spec(chunk=5):
    return parse_spec(SMALL % chunk)


def _read(out):
    pq = pytest.importorskip("pyarrow.parquet")
    return pq.read_table(out / "sweep.parquet").to_pydict()


def _square(x):
    return x * x


def test_the_product_has_every_combination_once():
    spec = _spec()
    assert spec.n_points == 3 * 2 * 1 * 2 * 1 * 2 * 2 == 48
    points = {tuple(sorted(spec.point(i).items())) for i in range(spec.n_points)}
    assert len(points) == spec.n_points
    assert {p["rope"] for p in map(spec.point, range(spec.n_points))} == {3.0, 6.0, 9.0}


def test_a_point_is_the_simulation_a_user_would_run_by_hand():
    spec = _spec()
    i = next(i for i in range(spec.n_points) if spec.point(i) == {
        "rope": 9.0, "payload": 3.0, "hook_mass": 100.0, "travel": 5.0, "speed": 0.8,
        "shaper": "zvd", "spread": 0.1})
    row = evaluate_point(spec, i)
    crane = PendulumChain.slender(9.0, 3.0, 500.0, 100.0)
    cmd = shape(TrapezoidalMove.from_limits(5.0, 0.8, 0.4),
                multimode("zvd", crane.natural_frequencies(), 0.0, 0.05, prune_tol=1e-3))
    f = np.random.default_rng(np.random.SeedSequence(7).spawn(i + 1)[i]).uniform(0.9, 1.1, (3, 2))
    r = simulate(crane.scaled(f[:, 0], f[:, 1]), cmd, cmd.end_time + 10.0)
    res = np.degrees(metrics.residual_swing(r, 10.0))
    assert row["residual_max_deg"] == pytest.approx(res.max(), rel=1e-12)
    assert row["residual_mean_deg"] == pytest.approx(res.mean(), rel=1e-12)
    assert row["move_time_s"] == pytest.approx(cmd.end_time)
    _, v, _ = cmd.evaluate(np.linspace(0, cmd.end_time, 200_001))
    assert row["peak_command_m_s"] == pytest.approx(np.abs(v).max(), rel=1e-5)
    assert row["peak_command_m_s"] <= 0.8 * (1 + 1e-12)  # positive impulses never overshoot
    assert row["samples"] == 3 and row["error"] is None


def test_the_sweeps_phase_step_is_the_one_simulate_is_given():
    import dataclasses

    spec = dataclasses.replace(_spec(), max_phase_step=0.9)
    i = next(i for i in range(spec.n_points) if spec.point(i)["spread"] == 0.0
             and spec.point(i)["shaper"] == "zvd" and spec.point(i)["rope"] == 3.0)
    p = spec.point(i)
    crane = PendulumChain.slender(p["rope"], p["payload"], 500.0, p["hook_mass"])
    cmd = shape(TrapezoidalMove.from_limits(p["travel"], p["speed"], 0.4),
                multimode("zvd", crane.natural_frequencies(), 0.0, 0.05, prune_tol=1e-3))
    got = {}
    for step in (0.9, 0.25):
        r = simulate(crane, cmd, cmd.end_time + 10.0, max_phase_step=step)
        got[step] = float(np.degrees(metrics.residual_swing(r, 10.0)))
    row = evaluate_point(spec, i)
    assert row["residual_max_deg"] == pytest.approx(got[0.9], rel=1e-12)
    assert got[0.9] != got[0.25]  # the setting reaches the integrator
    assert row["residual_max_deg"] == pytest.approx(got[0.25], rel=1e-4)  # and costs little


def test_sample_streams_are_the_spawned_seed_sequences():
    children = np.random.SeedSequence(11).spawn(5)
    for i, child in enumerate(children):
        assert np.array_equal(sample_rng(11, i).random(4), np.random.default_rng(child).random(4))


def test_local_and_process_executors_agree_in_order():
    tasks = list(range(7))
    with ProcessExecutor(2) as ex:
        assert ex.map(_square, tasks) == [t * t for t in tasks]
    assert LocalExecutor().map(_square, tasks) == [t * t for t in tasks]
    assert [list(c) for c in chunks(7, 3)] == [[0, 1, 2], [3, 4, 5], [6]]


def test_identical_bits_whatever_the_executor_workers_and_chunk_size(tmp_path):
    pytest.importorskip("dask.distributed")
    base = run_sweep(_spec(5), tmp_path / "local", LocalExecutor())
    assert base["points"] == 48 and base["failed_points"] == 0
    with make_executor("dask", workers=2) as ex:
        run_sweep(_spec(3), tmp_path / "dask", ex)
    with make_executor("processes", workers=2) as ex:
        run_sweep(_spec(48), tmp_path / "procs", ex)
    a = _read(tmp_path / "local")
    for other in ("dask", "procs"):
        b = _read(tmp_path / other)
        assert list(b) == list(COLUMNS)
        for c in COLUMNS:
            assert a[c] == b[c], c  # equal floats, bit for bit
    assert a["index"] == list(range(48))


def _stop_after(n):
    """An ``on_chunk`` that interrupts the sweep once ``n`` chunks are written."""
    seen = []

    def on_chunk(k):
        seen.append(k)
        if len(seen) == n:
            raise KeyboardInterrupt
    return on_chunk


def test_an_interrupted_sweep_resumes_without_recomputing(tmp_path, monkeypatch):
    pytest.importorskip("pyarrow")
    import antisway.cranefile.sweep as sw

    spec = _spec(8)  # 6 chunks
    out = tmp_path / "run"

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, on_chunk=_stop_after(2))
    parts = sorted(p.name for p in (out / "parts").iterdir())
    assert parts == ["part-000000.parquet", "part-000001.parquet"]
    assert not (out / "sweep.parquet").exists()  # no final file with missing chunks
    computed = []
    real = sw.evaluate_chunk
    monkeypatch.setattr(sw, "evaluate_chunk", lambda task: computed.append(task[1].start) or real(task))
    summary = run_sweep(spec, out, resume=True)
    assert sorted(computed) == [16, 24, 32, 40] and summary["reused_chunks"] == 2
    fresh = tmp_path / "fresh"
    monkeypatch.setattr(sw, "evaluate_chunk", real)
    run_sweep(spec, fresh)
    assert _read(out) == _read(fresh)
    assert sorted(p.name for p in out.iterdir()) == [".antisway-output", "summary.json", "sweep.json", "sweep.parquet"]


def test_a_damaged_part_is_recomputed_not_trusted(tmp_path):
    pytest.importorskip("pyarrow")
    spec = _spec(12)
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, on_chunk=lambda k: (_ for _ in ()).throw(KeyboardInterrupt))
    (out / "parts" / "part-000000.parquet").write_bytes(b"PAR1 broken")
    summary = run_sweep(spec, out, resume=True)
    assert summary["computed_chunks"] == 4 and summary["reused_chunks"] == 0


def test_a_part_copied_over_another_is_recomputed_not_trusted(tmp_path, monkeypatch):
    # same row count, valid Parquet, other points: only its chunk fingerprint tells
    pytest.importorskip("pyarrow")
    import antisway.cranefile.sweep as sw

    spec = _spec(8)  # 6 chunks of 8 points
    out = tmp_path / "run"

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, on_chunk=_stop_after(2))
    parts = out / "parts"
    (parts / "part-000001.parquet").write_bytes((parts / "part-000000.parquet").read_bytes())
    computed = []
    real = sw.evaluate_chunk
    monkeypatch.setattr(sw, "evaluate_chunk", lambda task: computed.append(task[1].start) or real(task))
    summary = run_sweep(spec, out, resume=True)
    assert sorted(computed) == [8, 16, 24, 32, 40] and summary["reused_chunks"] == 1
    rows = _read(out)
    assert rows["index"] == list(range(spec.n_points))  # no point lost, none twice


def test_pool_workers_exit_when_their_parent_is_killed(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    script = tmp_path / "parent.py"
    script.write_text(
        "import time\n"
        "from antisway.executors import ProcessExecutor\n"
        "if __name__ == '__main__':\n"
        "    ex = ProcessExecutor(2)\n"
        "    [f.result() for f in [ex.submit(time.sleep, 0.5) for _ in range(2)]]\n"
        "    print(' '.join(str(p) for p in ex._pool._processes), flush=True)\n"
        "    time.sleep(600)\n")
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    workers = [int(p) for p in parent.stdout.readline().split()]
    assert len(workers) == 2
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    deadline = time.monotonic() + 20.0
    alive = workers
    while alive and time.monotonic() < deadline:
        time.sleep(0.2)
        alive = [w for w in workers if _alive(w)]
    assert not alive, f"workers {alive} outlived their parent"


def _alive(pid):
    import os
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False
    except OSError:  # pragma: no cover - not Linux
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        return True


def test_resume_refuses_another_sweep_and_an_occupied_directory_is_kept(tmp_path):
    pytest.importorskip("pyarrow")
    out = tmp_path / "run"
    run_sweep(_spec(8), out)
    with pytest.raises(ValueError, match="different sweep"):
        run_sweep(_spec(4), out, resume=True)
    with pytest.raises(ValueError, match="not empty"):
        run_sweep(_spec(8), out)
    keep = tmp_path / "mine"
    keep.mkdir()
    (keep / "notes.txt").write_text("x")
    with pytest.raises(ValueError, match="not empty"):
        run_sweep(_spec(8), keep)
    assert (keep / "notes.txt").read_text() == "x"
    with pytest.raises(ValueError, match="nothing to resume"):
        run_sweep(_spec(8), tmp_path / "new", resume=True)


@pytest.mark.parametrize("line, message", [
    ("rope = []", "sweep.rope must not be empty"),
    ("rope = {min = 3.0, max = 1.0, count = 3}", "sweep.rope.max must be >= min"),
    ("speed = [nan]", "sweep.speed"),
    ("shaper = ['zvd', 'bogus']", "sweep.shaper"),
    ("samples = 0", "sweep.samples"),
    ("spread = [0.7]", "sweep.spread"),
    ("colour = 3", "colour"),
    ("max_phase_step = 0", "sweep.max_phase_step"),
    ("max_phase_step = 1.5", "sweep.max_phase_step"),
    ("rope = {min = 1.0, max = 9.0, count = 10000}\\nspeed = {min = 0.1, max = 1.0, count = 10000}",
     "at most"),
])
def test_bad_sweep_sections_are_refused_naming_the_key(line, message):
    from antisway.cranefile.reader import ConfigError

    text = SMALL % 5
    key = line.split(" =")[0]
    text = "\n".join(l for l in text.splitlines() if not l.startswith(key + " ="))
    with pytest.raises(ConfigError, match=message):
        parse_spec(text + "\n" + line.replace("\\n", "\n") + "\n")


def test_a_move_too_violent_for_the_rope_is_reported_not_scored():
    text = (SMALL % 5).replace("rope = {min = 3.0, max = 9.0, count = 3}", "rope = [0.2]")
    text = text.replace("a_max = 0.4", "a_max = 20.0").replace("v_max = 0.8", "v_max = 20.0")
    spec = parse_spec(text)
    row = evaluate_point(spec, 0)
    assert row["error"] and row["residual_max_deg"] is None


def test_the_cli_runs_a_sweep_and_refuses_a_file_without_one(tmp_path, capsys):
    from antisway.cli import main

    cfg = tmp_path / "s.toml"
    cfg.write_text(SMALL % 8)
    assert main(["sweep", str(cfg), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    assert "48 points in 6 chunks" in capsys.readouterr().out
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["points"] == 48 and math.isclose(
        summary["per_shaper"]["none"]["points"] + summary["per_shaper"]["zvd"]["points"], 48)
    plain = tmp_path / "plain.toml"
    plain.write_text((SMALL % 8).split("[sweep]")[0])
    assert main(["sweep", str(plain), "--out", str(tmp_path / "p")]) == 2
    assert "no [sweep] section" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()
    # --workers alone asks for a pool of that many; with --executor local it is refused
    assert main(["sweep", str(cfg), "--executor", "local", "--workers", "2", "--out",
                 str(tmp_path / "q")]) == 2


def test_submit_runs_a_job_where_the_chunks_run_and_hands_back_its_error():
    import math

    from antisway.executors import make_executor

    with make_executor("local") as ex:
        assert ex.submit(math.hypot, 3.0, 4.0).result() == 5.0
        with pytest.raises(ValueError, match="math domain"):
            ex.submit(math.sqrt, -1.0).result()
    with make_executor("processes", 1) as ex:
        assert ex.submit(math.hypot, 5.0, 12.0).result() == 13.0
