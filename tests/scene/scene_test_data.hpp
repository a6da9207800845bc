#pragma once
/// A scene that sets every field to a value other than its default, in canonical form (what
/// scene_to_json writes), shared by the round-trip and schema tests.
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

namespace lamina::test {

/// Creates the texture and mesh files it names inside `dir` (absolute paths, so the
/// canonical form is the input itself).
inline nlohmann::json full_scene_json(const std::filesystem::path& dir) {
  std::ofstream(dir / "fibres.png") << "png";
  std::ofstream(dir / "bowl.obj") << "v 0 0 0\n";
  nlohmann::json j = nlohmann::json::parse(R"({
    "version": 1, "name": "everything", "seed": 18446744073709551615,
    "time": {"fps": 24, "substeps": 7, "frames": 12},
    "gravity": [0.5, 0, -3],
    "materials": {
      "paper": {"density": 700, "youngs_modulus": 1.5e6, "poisson_ratio": 0.15,
                "thickness": 0.0003, "rayleigh_alpha": 0.4, "rayleigh_beta": 0.05,
                "air_drag": 0.9, "bending_stiffness": 0.001, "toughness": 3.5,
                "toughness_texture": {"image": "IMAGE", "size": [0.5, 0.25]},
                "fracture_energy": 25,
                "fracture_energy_texture": {"image": "IMAGE", "size": [0.3, 0.3]},
                "anisotropy": {"fibre_angle_deg": 30, "scales": [1.2, 0.8],
                               "angle_texture": {"noise": {"scale": 0.02, "amplitude": 0.3}}}},
      "foil": {"density": 1200, "youngs_modulus": 2e6, "poisson_ratio": 0.2,
               "thickness": 0.0002, "rayleigh_alpha": 0.5, "rayleigh_beta": 0.1,
               "air_drag": 0.9995, "bending_stiffness": "auto", "toughness": 20,
               "fracture_energy": 90,
               "anisotropy": {"fibre_angle_deg": 0, "scales": [1, 1]}},
      "leather": {"density": 900, "youngs_modulus": 1.6e6, "poisson_ratio": 0,
                  "thickness": 0.001, "rayleigh_alpha": 0, "rayleigh_beta": 0,
                  "air_drag": 1, "bending_stiffness": 0, "toughness": 50,
                  "toughness_texture": {"noise": {"scale": 0.1, "amplitude": 0.5}},
                  "fracture_energy": 400,
                  "fracture_energy_texture": {"noise": {"scale": 0.03, "amplitude": 0.2}},
                  "anisotropy": {"fibre_angle_deg": -45, "scales": [2, 0.5],
                                 "angle_texture": {"image": "IMAGE", "size": [1, 2]}}}
    },
    "sheet": {
      "outline": [[0, 0], [2, 0], [2, 1], [1, 1.5], [0, 1]],
      "holes": [[[0.2, 0.2], [0.4, 0.2], [0.3, 0.4]], [[1.2, 0.2], [1.6, 0.2], [1.6, 0.6], [1.2, 0.6]]],
      "notches": [[[1, 0], [1, 0.1]], [[0.5, 0.5], [0.6, 0.7]]],
      "placement": {"origin": [0, 0, 1], "rotation_deg": [90, 0, 15]},
      "layers": [{"material": "paper", "color": [1, 0, 0.5]}, {"material": "foil", "color": [0.1, 0.2, 0.3],
                  "texture": {"image": "IMAGE", "size": [0.25, 0.5]}}],
      "layer_gap": 0.0001, "spring_stiffness": 1e4, "spring_break": 1.5, "spring_limit": [0.7, 1.3]
    },
    "mesh": {"max_edge": 0.05, "min_edge": 0.005, "adaptive": false, "remesh": true, "coarsen": false,
             "refine_fraction": 0.7,
             "gradation": 0.3, "min_angle_deg": 25,
             "refine": [{"circle": {"center": [0.5, 0.5], "radius": 0.1}}, {"box": [[0, 0], [0.2, 0.1]]}]},
    "fracture": {"enabled": false, "relaxation": false, "min_vertex_distance": 0.002, "snap_fraction": 0.1,
                 "min_crack_angle_deg": 20, "max_cuts_per_frame": 50, "criterion": "force",
                 "cut_every": "frame", "max_crack_speed": 12.5,
                 "relaxation_radius": 0.01},
    "solver": {"bending": "explicit", "coarse_space": "rotations", "pcg_tolerance": 1e-8, "pcg_max_iterations": 500,
               "strain_limit": [0.95, 1.05], "bend_limit_deg": 120, "strain_limit_iterations": 2, "stress_stiffness": false,
               "reuse_coarse_levels": true},
    "contact": {"self": true, "thickness": 0.0004, "friction": 0.5, "ccd_passes": 3},
    "handles": [
      {"region": {"box": [[0, 0], [0.1, 1]]}, "layers": [0, 1],
       "keyframes": [{"t": 0, "translate": [0, 0, 0], "rotate_deg": [0, 0, 0]},
                     {"t": 1.5, "translate": [0.1, 0, 0.2], "rotate_deg": [0, 45, 0], "pivot": [0, 0.5, 1]}]},
      {"region": {"circle": {"center": [2, 0.5], "radius": 0.1}}, "layers": "all", "keyframes": []}
    ],
    "obstacles": [
      {"type": "sphere", "center": [1, 0.5, 2], "radius": 0.2, "dynamic": true, "mass": 3,
       "velocity": [0, 0, -5], "friction": 0.1},
      {"type": "plane", "point": [0, 0, -0.5], "normal": [0, 0, 1], "dynamic": false,
       "friction": 0.6, "keyframes": []},
      {"type": "box", "center": [0, 0, 0.5], "size": [0.2, 0.3, 0.4], "dynamic": false,
       "friction": 0.3, "keyframes": [{"t": 0.5, "translate": [0, 1, 0], "rotate_deg": [0, 0, 10], "pivot": [0, 0, 0.5]}]},
      {"type": "mesh", "path": "MESH", "dynamic": false, "friction": 0, "keyframes": []}
    ],
    "camera": {"eye": [1, -2, 2], "target": [1, 0.5, 0], "up": [0, 0, 1], "fov_deg": 35},
    "output": {"every": 2, "formats": ["ply", "obj", "vtu"], "checkpoint_every": 5}
  })");
  j["materials"]["paper"]["toughness_texture"]["image"] = (dir / "fibres.png").string();
  j["materials"]["paper"]["fracture_energy_texture"]["image"] = (dir / "fibres.png").string();
  j["materials"]["leather"]["anisotropy"]["angle_texture"]["image"] = (dir / "fibres.png").string();
  j["sheet"]["layers"][1]["texture"]["image"] = (dir / "fibres.png").string();
  j["obstacles"][3]["path"] = (dir / "bowl.obj").string();
  return j;
}

}  // namespace lamina::test
