#pragma once
/// A small run folder written by hand, so the renderer is tested without the simulator:
/// a 0.3 m square sheet folded into a U (a cube missing three sides), two layers, a notch,
/// a crack cut in layer 0 only and one cut in both layers, a sphere resting in the fold beside the
/// crack, a floor plane and a box beside it; frames 0, 1, 2 with the sphere moving.
#include <filesystem>
#include <string>

#include "lamina/io/image.hpp"
#include "lamina/io/ply.hpp"
#include "lamina/mesh/material_mesh.hpp"

namespace lamina::test {

/// Layer colours of the fixture's scene (linear RGB): an orange top, a blue bottom.
inline const Eigen::Vector3f kLayer0Color{0.9f, 0.45f, 0.1f};
/// Given in the scene as "#3366e6".
Eigen::Vector3f layer1_color();

/// The fixture's material mesh: a 6×6 grid of 0.05 m cells, two triangles each. With
/// `cuts`, the constrained edges along v = 0.15 are: a notch [0, 0.05] (both layers), a cut in
/// layer 0 over [0.05, 0.15] and a cut in both layers over [0.15, 0.2].
MaterialMesh fixture_material(bool cuts);
/// Layer `layer` at `frame`: the folded sheet (layer 1 one gap outside layer 0), nodes =
/// material vertices, a tension across the crack line in the stress.
LayerFrame fixture_layer(int layer, int frame);

/// Writes the run into a fresh folder named `name` under the test tmp dir and returns it.
/// `with_stats` = false leaves stats.jsonl out.
std::filesystem::path write_fixture_run(const std::string& name, bool with_stats = true);

/// Compares with tests/render/golden/<name>.png: same size, mean |difference| ≤ 1 level and
/// at most 0.5 % of pixels off by more than 16 levels. LAMINA_UPDATE_GOLDEN=1 in the
/// environment writes the image beside the golden as <name>.new.png and fails: a person
/// replaces the golden. On a mismatch the image is saved beside the test output for
/// inspection. Returns a message, empty on success.
std::string compare_with_golden(const Image& image, const std::string& name);

/// Pixels of `img` whose colour is within `tol` levels of sRGB(c) in every channel.
int pixels_near(const Image& img, const Eigen::Vector3f& c, int tol);

/// The colour of the pixel holding screen point p (x, y in pixels), in linear RGB; a point
/// outside the image fails the test and reads the nearest edge pixel.
Eigen::Vector3f linear_at(const Image& img, const Eigen::Vector3d& p);

/// How far the pixel's hue is from `base`: flat shading scales linear RGB by one light
/// factor, so a face of colour `base` has base / max(base) once divided by its largest
/// channel. Returns the largest channel difference of the two normalised colours.
double hue_distance(const Eigen::Vector3f& pixel, const Eigen::Vector3f& base);

}  // namespace lamina::test
