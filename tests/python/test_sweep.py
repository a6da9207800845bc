"""lamina sweep: a 2 × 2 × 2 sweep of a small scene written, run with GNU parallel,
collected, checked against each run's summary and material mesh, resumed after a kill; the
Slurm script checked for its array range and the job each task runs."""
import csv
import json
import os
import re
import shlex
import shutil
import struct
import subprocess

import numpy as np
import pytest

import lamina
from conftest import BINARY, SCENES, TMP, assert_same_run, lamina_cli

SMALL = SCENES / "small_tear.json"
VARY = ["--vary", "materials.paper.toughness=10,60",
        "--vary", "handles.1.keyframes.1.translate=[0,0.002,0],[0,0.004,0]",
        "--seeds", "1-2"]


@pytest.fixture(scope="module")
def sweep():
    """The sweep folder, written and run once with GNU parallel for the tests below, which
    run in this file's order."""
    out = TMP / "sweep"
    shutil.rmtree(out, ignore_errors=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    lamina_cli("sweep", SMALL, *VARY, "-o", out)
    proc = subprocess.run([str(out / "run-parallel"), "-j", "2"], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return out


def crack_length(mesh, layer=0):
    cut = (mesh.edge_kinds == lamina.EDGE_CUT) & ((mesh.edge_layers >> layer) & 1 == 1)
    ends = mesh.vertices[mesh.edges[cut]]
    return np.linalg.norm(ends[:, 0] - ends[:, 1], axis=1).sum()


def test_each_combination_has_its_resolved_scene_and_one_job(sweep):
    jobs = (sweep / "jobs.txt").read_text().splitlines()
    manifest = json.loads((sweep / "sweep.json").read_text())
    assert len(jobs) == len(manifest["runs"]) == 8
    assert [a["path"] for a in manifest["axes"]] == [
        "materials.paper.toughness", "handles.1.keyframes.1.translate", "seed"]
    for k, (job, run) in enumerate(zip(jobs, manifest["runs"])):
        name = f"{k:03d}"
        assert run["name"] == name
        # The jobs call the binary that wrote the sweep, by its path.
        binary = shlex.quote(os.path.realpath(BINARY))
        assert job == (f"{binary} run scenes/{name}.json -o runs/{name} --continue "
                       "--threads 1 --progress none")
        # The first axis varies slowest, the seed fastest.
        toughness, translate, seed = run["values"]
        assert (toughness, translate, seed) == ([10, 60][k // 4],
                                                [[0, 0.002, 0], [0, 0.004, 0]][k // 2 % 2],
                                                1 + k % 2)
        expected = lamina.Scene(SMALL, set=[f"materials.paper.toughness={toughness}",
                                            f"handles.1.keyframes.1.translate={translate}",
                                            f"seed={seed}"])
        assert (sweep / "scenes" / f"{name}.json").read_text() == expected.to_json() + "\n"


def test_gnu_parallel_ran_every_job_once(sweep):
    log = (sweep / "joblog.txt").read_text().splitlines()[1:]
    assert len(log) == 8 and all(line.split("\t")[6] == "0" for line in log)
    for k in range(8):
        summary = json.loads((sweep / "runs" / f"{k:03d}" / "summary.json").read_text())
        assert (summary["status"], summary["frames_done"]) == ("completed", 4)


def test_a_run_of_the_sweep_is_the_run_of_its_settings(sweep, fresh_dir):
    direct = fresh_dir / "direct"
    lamina_cli("run", SMALL, "-o", direct, "--threads", "1", "--progress", "none",
               "--set", "materials.paper.toughness=60",
               "--set", "handles.1.keyframes.1.translate=[0,0.004,0]", "--seed", "2")
    assert_same_run(sweep / "runs" / "007", direct)


def test_collect_writes_every_summary_into_the_csv(sweep):
    lamina_cli("sweep", "collect", sweep)
    with open(sweep / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 8
    assert list(rows[0])[:4] == ["run", "materials.paper.toughness",
                                 "handles.1.keyframes.1.translate", "seed"]
    for row in rows:
        run = sweep / "runs" / row["run"]
        summary = json.loads((run / "summary.json").read_text())
        assert row["status"] == summary["status"]
        for key in ("frames_done", "frames_planned", "triangles", "vertices", "springs_alive"):
            assert int(row[key]) == summary[key], key
        for key in ("kinetic_energy", "elastic_energy", "wall_s"):
            assert float(row[key]) == summary[key], key
        assert int(row["cuts_0"]) == summary["cuts"][0]
        assert int(row["fragments_0"]) == summary["fragments"][0]
        # The crack length is measured on the run's last material mesh, notches left out.
        last = sorted((run / "material").glob("*.ply"))[-1]
        assert float(row["crack_length_0"]) == pytest.approx(
            crack_length(lamina.read_material_mesh(last)), rel=1e-12)
    # The varied values had their effect: the seed changes the toughness texture's noise,
    # and a sheet six times tougher tears less (under "energy", whose "auto" fracture energy
    # grows with the square of the toughness, not at all in these four frames).
    by_seed = {}
    for row in rows:
        key = (row["materials.paper.toughness"], row["handles.1.keyframes.1.translate"])
        by_seed.setdefault(key, set()).add(row["crack_length_0"])
    assert any(len(lengths) > 1 for lengths in by_seed.values())
    weak = np.mean([float(r["crack_length_0"]) for r in rows
                    if r["materials.paper.toughness"] == "10"])
    tough = np.mean([float(r["crack_length_0"]) for r in rows
                     if r["materials.paper.toughness"] == "60"])
    assert weak > 0 and weak > 2 * tough


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_collect_plots_pieces_and_crack_length(sweep):
    lamina_cli("sweep", "collect", sweep, "--x", "materials.paper.toughness")
    for name in ("fragments", "crack_length"):
        assert png_size(sweep / "plots" / f"{name}.png") == (800, 500)
        svg = (sweep / "plots" / f"{name}.svg").read_text()
        # One line per value of the other axis, averaged over the seeds.
        assert "translate=[0,0.002,0]" in svg and "translate=[0,0.004,0]" in svg
        assert "mean over the seeds" in svg
    bad = lamina_cli("sweep", "collect", sweep, "--x", "mesh.max_edge", check=False)
    assert bad.returncode == 2 and "does not vary" in bad.stderr


def test_the_slurm_script_runs_one_job_per_array_task(sweep):
    script = (sweep / "slurm.sbatch").read_text()
    assert re.search(r"^#SBATCH --array=0-7$", script, re.M)
    assert re.search(r"^#SBATCH --cpus-per-task=1$", script, re.M)
    # Run as Slurm would run task 5 (no cluster needed: #SBATCH lines are comments). The run
    # is done, so the job skips it.
    env = dict(os.environ, SLURM_ARRAY_TASK_ID="5", SLURM_SUBMIT_DIR=str(sweep))
    task = subprocess.run(["bash", str(sweep / "slurm.sbatch")], env=env, capture_output=True,
                          text=True, timeout=60)
    assert task.returncode == 0, task.stderr
    assert "runs/005 (already done)" in task.stderr
    env["SLURM_ARRAY_TASK_ID"] = "8"
    beyond = subprocess.run(["bash", str(sweep / "slurm.sbatch")], env=env,
                            capture_output=True, text=True, timeout=60)
    assert beyond.returncode == 2 and "no line for task 8" in beyond.stderr


def test_launching_again_skips_finished_runs_and_resumes_killed_ones(sweep, fresh_dir):
    killed = sweep / "runs" / "003"
    whole = fresh_dir / "whole"
    shutil.copytree(killed, whole)
    # Killed after its checkpoint at frame 2: no summary, nothing later.
    (killed / "summary.json").unlink()
    (killed / "checkpoints" / "00004.ckpt").unlink()
    finished = sweep / "runs" / "004" / "summary.json"
    before = finished.stat().st_mtime_ns
    proc = subprocess.run([str(sweep / "run-parallel")], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.count("(already done)") == 7
    assert "resuming at frame 2" in (killed / "log.txt").read_text()
    assert finished.stat().st_mtime_ns == before
    assert_same_run(whole, killed)


def test_a_sweep_folder_is_not_overwritten_and_bad_values_are_named(sweep, fresh_dir):
    again = lamina_cli("sweep", SMALL, *VARY, "-o", sweep, check=False)
    assert again.returncode == 2 and "--force" in again.stderr
    bad = lamina_cli("sweep", SMALL, "--vary", "materials.paper.toughness=10,-1",
                     "-o", fresh_dir / "bad", check=False)
    assert bad.returncode == 65 and "run 001 (materials.paper.toughness=-1)" in bad.stderr
    assert not (fresh_dir / "bad").exists()
    seeds = lamina_cli("sweep", SMALL, "--seeds", "5-2", "-o", fresh_dir / "s", check=False)
    assert seeds.returncode == 2 and "A ≤ B" in seeds.stderr
