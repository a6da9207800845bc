"""Steering a grip from Python and watching the sheet tear where it pulls (docs/python.md).

    PYTHONPATH=build/release/python python3 examples/steer_and_tear.py [OUT]

Each `# %%` block is a notebook cell. The run goes to OUT (default out/steer_and_tear), a
run folder like any other: `lamina render OUT`, `lamina info OUT`.
"""
# %% A scene as a dict: a 20 × 10 cm paper strip with two notches in its top edge and three
# grips along it, which hold still unless steered.
import pathlib
import sys

import numpy as np

import lamina

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/steer_and_tear")
grip = lambda u0, u1: {"region": {"box": [[u0, 0.09], [u1, 0.11]]}}
scene = lamina.Scene({
    "version": 1,
    "name": "steer_and_tear",
    "time": {"fps": 30, "substeps": 5, "frames": 6},
    "gravity": [0, 0, 0],
    "materials": {"paper": {"toughness": 10}},
    "sheet": {"size": [0.2, 0.1],
              "notches": [[[0.05, 0.1], [0.05, 0.08]], [[0.15, 0.1], [0.15, 0.08]]]},
    "mesh": {"max_edge": 0.02, "min_edge": 0.01},
    "handles": [grip(-0.01, 0.04), grip(0.07, 0.13), grip(0.16, 0.21)],
})
print(scene)

# %% A run folder, written as `lamina run` writes it, while Python pulls the left grip 2 mm
# further left each frame. Each target is reached at the end of the next frame.
with lamina.Run(scene, out, force=True, quiet=True) as run:
    sim = run.simulation
    for frame in range(scene.frames):
        sim.steer_handle(0, translate=[-0.002 * (frame + 1), 0, 0])
        stats = run.advance_frame()
        cracks = stats["cut_log"]
        if cracks:
            u, v = cracks[0]["point"]
            print(f"frame {stats['frame']}: {len(cracks)} crack(s), the first at "
                  f"({u:.3f}, {v:.3f}) m at {cracks[0]['ratio']:.2f} × its threshold; "
                  f"{stats['fragments'][0]} piece(s)")

# %% The state as numpy arrays: the layer's nodes and faces, the material mesh's cracks.
layer = sim.layer(0)
print(layer, "positions", layer.positions.shape, "stress", layer.stress.shape)
mesh = sim.material_mesh()
cracks = mesh.edges[mesh.edge_kinds == lamina.EDGE_CUT]
ends = mesh.vertices[cracks]
length = np.linalg.norm(ends[:, 0] - ends[:, 1], axis=1).sum()
print(f"{len(cracks)} cracked edges, {100 * length:.1f} cm of crack, "
      f"all left of the middle: {bool(np.all(ends[..., 0] < 0.1))}")
# Where the sheet is stretched most: the face with the largest σ_uu, at its centroid.
face = int(np.argmax(layer.stress[:, 0]))
print("largest σ_uu", f"{layer.stress[face, 0]:.3g} Pa at",
      layer.uv[layer.faces[face]].mean(axis=0).round(3))

# %% The steering is in the run's scene: replaying it repeats the run bit for bit.
print(f"lamina run {out}/scene.resolved.json -o {out}-replay   # the same frames")
print(f"lamina render {out} --mp4 {out}/steer.mp4")
