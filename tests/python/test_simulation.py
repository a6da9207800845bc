"""lamina.Simulation: arrays of the documented shapes, substeps that add up to frames,
checkpoints that continue bit for bit, errors that leave the interpreter running, and a
handle steered from Python that tears the sheet where it pulls."""
import numpy as np
import pytest

import lamina
from conftest import SCENES, SOURCE_DIR

SMALL = SCENES / "small_tear.json"
NOTCHES = SCENES / "two_notches.json"


def untimed(stats):
    return {k: v for k, v in stats.items() if not k.endswith("_ms")}


def test_layer_arrays_have_the_documented_shapes_and_types():
    sim = lamina.Simulation(SMALL)
    stats = sim.stats()
    layer = sim.layer(0)
    n, f = stats["nodes"][0], stats["triangles"]
    assert layer.positions.shape == (n, 3) and layer.positions.dtype == np.float64
    assert layer.velocities.shape == (n, 3)
    assert layer.uv.shape == (n, 2)
    assert layer.faces.shape == (f, 3) and layer.faces.dtype == np.int32
    assert layer.stress.shape == (f, 3)
    assert layer.faces.min() == 0 and layer.faces.max() == n - 1
    # Frame 0: the sheet lies in z = 0 as placed (no placement: world = (u, v, 0)), at rest.
    assert np.array_equal(layer.positions[:, :2], layer.uv)
    assert not layer.positions[:, 2].any() and not layer.velocities.any()
    mesh = sim.material_mesh()
    assert mesh.vertices.shape == (stats["vertices"], 2) and mesh.faces.shape == (f, 3)
    assert mesh.vertex_ids.shape == (stats["vertices"],) and mesh.vertex_ids.dtype == np.int64
    assert mesh.edges.shape == (len(mesh.edge_kinds), 2)
    # The notch is two pre-cut edges (its end splits it at a vertex), cut in layer 0.
    notch = mesh.edge_kinds == lamina.EDGE_PRECUT
    assert notch.sum() == stats["cuts"][0] == 2
    assert np.all(mesh.edge_layers[notch] & 1)
    length = np.linalg.norm(np.subtract(*mesh.vertices[mesh.edges[notch]].transpose(1, 0, 2)),
                            axis=1).sum()
    assert length == pytest.approx(0.02, rel=1e-12)


def test_arrays_are_read_only_snapshots_that_outlive_the_frame():
    sim = lamina.Simulation(SMALL)
    before = sim.layer(0).positions
    kept = before.copy()
    with pytest.raises(ValueError):
        before[0, 0] = 1.0
    stats = sim.advance_frame()
    assert stats["frame"] == 1 and stats["new_cuts"] > 0
    # The frame cut the sheet (more nodes) and moved it; the old view still shows frame 0.
    assert np.array_equal(before, kept)
    assert sim.layer(0).positions.shape[0] > before.shape[0]
    del sim
    assert np.array_equal(before, kept)


@pytest.mark.parametrize("cut_every", ["frame", "substep"])
def test_substeps_add_up_to_the_same_frame_bit_for_bit(cut_every):
    setting = [f"fracture.cut_every={cut_every}"]
    by_frame = lamina.Simulation(SMALL, set=setting)
    by_substep = lamina.Simulation(SMALL, set=setting)
    for _ in range(2):
        frame_stats = by_frame.advance_frame()
        results = [by_substep.advance_substep() for _ in range(5)]
        assert results[:4] == [None] * 4 and by_substep.substep == 0
        assert untimed(results[4]) == untimed(frame_stats)
    a, b = by_frame.layer(0), by_substep.layer(0)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.faces, b.faces)
    # Mid-frame the simulation reports it, and a checkpoint is refused.
    by_substep.advance_substep()
    assert by_substep.substep == 1 and by_substep.frame == 2
    with pytest.raises(lamina.UsageError, match="under way"):
        by_substep.checkpoint("unused.ckpt")
    assert by_substep.advance_frame()["frame"] == 3


def test_a_checkpoint_continues_bit_for_bit(fresh_dir):
    sim = lamina.Simulation(SMALL)
    sim.advance_frame()
    sim.advance_frame()
    path = str(fresh_dir / "two.ckpt")
    sim.checkpoint(path)
    later = [untimed(sim.advance_frame()) for _ in range(2)]
    again = lamina.Simulation.from_checkpoint(SMALL, path)
    assert again.frame == 2
    assert [untimed(again.advance_frame()) for _ in range(2)] == later
    assert np.array_equal(again.layer(0).positions, sim.layer(0).positions)
    with pytest.raises(lamina.UsageError, match="another scene"):
        lamina.Simulation.from_checkpoint(lamina.Scene(SMALL, set=["seed=5"]), path)


def test_bad_indices_shapes_and_keyframes_raise_and_leave_the_simulation_usable():
    sim = lamina.Simulation(SOURCE_DIR / "tests" / "scenes" / "rich.json", set=["time.frames=1"])
    with pytest.raises(lamina.UsageError, match="no such layer"):
        sim.layer(2)
    with pytest.raises(lamina.UsageError, match="no such handle"):
        sim.handle(-1)
    with pytest.raises(lamina.UsageError, match="no such obstacle"):
        sim.steer_obstacle(5, translate=[0, 0, 1])
    with pytest.raises(lamina.UsageError, match=r"shape \(2,\), expected shape \(3,\)"):
        sim.steer_handle(0, translate=[1.0, 2.0])
    with pytest.raises(lamina.UsageError, match=r"shape \(3, 3\)"):
        sim.steer_handle(0, translate=np.eye(3))
    with pytest.raises(lamina.UsageError, match="not finite"):
        sim.steer_handle(0, rotate_deg=[0, float("nan"), 0])
    with pytest.raises(lamina.UsageError, match="strictly increasing"):
        sim.set_handle_keyframes(1, [{"t": 0.2}, {"t": 0.1}])
    with pytest.raises(lamina.UsageError, match="unknown key"):
        sim.set_handle_keyframes(1, [{"t": 0.2, "translation": [0, 0, 1]}])
    with pytest.raises(lamina.UsageError, match="dynamic"):
        sim.steer_obstacle(0, translate=[0, 0, 1])
    with pytest.raises(lamina.UsageError, match="after now"):
        sim.steer_handle(0, translate=[0, 0, 1], at=0.0)
    # None of that changed the scene; the simulation goes on.
    assert sim.handle(1)["keyframes"] == lamina.Scene(sim.scene).to_dict()["handles"][1]["keyframes"]
    assert sim.advance_frame()["frame"] == 1


def test_a_handle_and_an_obstacle_report_what_they_hold_and_where_they_are():
    sim = lamina.Simulation(SOURCE_DIR / "tests" / "scenes" / "rich.json")
    held = sim.handle(1)
    layer = sim.layer(0)
    # Handle 1 holds layer 0's nodes inside its circle of radius 0.03 around (0.3, 0.1).
    assert set(held["layers"]) == {0}
    uv = layer.uv[held["indices"]]
    assert np.all(np.linalg.norm(uv - [0.3, 0.1], axis=1) <= 0.03 + 1e-12)
    assert held["rest"].shape == (len(held["indices"]), 3)
    assert np.allclose(held["rest"], layer.positions[held["indices"]], rtol=0, atol=1e-15)
    box = sim.obstacle(1)
    assert not box["dynamic"] and box["rotation"].shape == (3, 3)
    assert box["position"] == pytest.approx((0, 0, 0.05), abs=1e-12)


def steered_cuts(grip, direction, frames=4):
    """Pulls grip `grip` of two_notches.json sideways by 2 mm a frame; returns the material
    points of the cracks made."""
    sim = lamina.Simulation(NOTCHES)
    points = []
    for frame in range(frames):
        if grip is not None:
            sim.steer_handle(grip, translate=[direction * 0.002 * (frame + 1), 0, 0])
        points += [cut["point"] for cut in sim.advance_frame()["cut_log"]]
    return sim, np.array(points).reshape(-1, 2)


def test_a_handle_steered_from_python_tears_the_sheet_where_it_pulls():
    # Held still, the sheet does not tear.
    _, still = steered_cuts(None, 0)
    assert len(still) == 0
    # The left grip pulled left opens the left notch (its tip at (0.05, 0.08)); the right
    # notch, 10 cm away, stays shut. And the other way round.
    left_sim, left = steered_cuts(0, -1)
    right_sim, right = steered_cuts(2, +1)
    assert len(left) > 0 and len(right) > 0
    assert np.linalg.norm(left[0] - [0.05, 0.08]) < 0.015
    assert np.linalg.norm(right[0] - [0.15, 0.08]) < 0.015
    assert np.all(left[:, 0] < 0.1) and np.all(right[:, 0] > 0.1)
    # The grip went where it was told: 8 mm to the left after four frames.
    grip = left_sim.handle(0)
    moved = left_sim.layer(0).positions[grip["indices"]] - grip["rest"]
    assert np.allclose(moved, [-0.008, 0, 0], rtol=0, atol=1e-12)
    keys = left_sim.handle(0)["keyframes"]
    assert [k["t"] for k in keys] == pytest.approx([0, 1 / 30, 2 / 30, 3 / 30, 4 / 30])


def test_a_kinematic_obstacle_steered_from_python_goes_where_it_is_sent():
    sim = lamina.Simulation(SOURCE_DIR / "tests" / "scenes" / "rich.json")
    # The box starts at (0, 0, 0.05); sent 20 cm up, it is there at the end of the frame
    # (t = 1/60 s), and the frame's stats report it there too.
    sim.steer_obstacle(1, translate=[0, 0, 0.2])
    stats = sim.advance_frame()
    assert sim.obstacle(1)["position"] == pytest.approx((0, 0, 0.25), abs=1e-12)
    assert stats["obstacles"][1]["position"] == pytest.approx([0, 0, 0.25], abs=1e-12)
    # Halfway through the next target, a frame later.
    sim.steer_obstacle(1, translate=[0, 0.1, 0.2], at=3 / 60)
    sim.advance_frame()
    assert sim.obstacle(1)["position"] == pytest.approx((0, 0.05, 0.25), abs=1e-12)
    assert [k["t"] for k in sim.obstacle(1)["keyframes"]] == pytest.approx([0, 1 / 60, 3 / 60])
