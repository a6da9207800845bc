#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lamina/core/atomic_file.hpp"
#include "lamina/io/image.hpp"
#include "lamina/io/obj_export.hpp"
#include "lamina/io/ply.hpp"
#include "lamina/io/pvd_collection.hpp"
#include "lamina/io/run_folder.hpp"
#include "lamina/io/vtu_export.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

/// A 0.2 × 0.1 m rectangle of material space at (1, 2), two triangles, lifted and tilted in
/// the world, with distinct per-node and per-face values so a mix-up shows.
LayerFrame square_frame() {
  LayerFrame fr;
  fr.uv.resize(4, 2);
  fr.uv << 1.0, 2.0, 1.2, 2.0, 1.2, 2.1, 1.0, 2.1;
  fr.x.resize(4, 3);
  fr.x << 0.0, 0.0, 0.5, 0.2, 0.0, 0.5, 0.2, 0.1, 0.55, 0.0, 0.1, 0.55;
  fr.v.resize(4, 3);
  fr.v << 0.1, 0.0, 0.0, 0.2, 0.0, 0.0, 0.3, 0.0, -1.0, 0.4, 0.0, -1.0;
  fr.faces.resize(2, 3);
  fr.faces << 0, 1, 2, 0, 2, 3;
  fr.stress.resize(2, 3);
  fr.stress << 1e5, 0.0, 0.0, 3e5, 1e5, 2e5;
  return fr;
}

struct ObjCounts {
  int v = 0, vt = 0, f = 0, vn = 0;
  std::vector<std::string> mtllib, usemtl;
  std::vector<Vec3> positions;
  std::vector<Vec2> texcoords;
  std::vector<std::array<std::pair<int, int>, 3>> faces;  ///< (vertex, texture) 1-based
};

/// A strict little OBJ reader for what encode_layer_obj writes: fails the test on any line
/// it does not understand.
ObjCounts parse_obj(const std::string& text) {
  ObjCounts c;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key.empty() || key[0] == '#') continue;
    if (key == "v") {
      Vec3 p;
      ls >> p.x() >> p.y() >> p.z();
      c.positions.push_back(p);
      ++c.v;
    } else if (key == "vt") {
      Vec2 t;
      ls >> t.x() >> t.y();
      c.texcoords.push_back(t);
      ++c.vt;
    } else if (key == "vn") {
      ++c.vn;
    } else if (key == "f") {
      std::array<std::pair<int, int>, 3> f{};
      for (auto& [a, b] : f) {
        char slash = 0;
        ls >> a >> slash >> b;
        EXPECT_EQ(slash, '/') << line;
      }
      EXPECT_FALSE(ls.fail()) << "bad indices in: " << line;
      std::string extra;
      EXPECT_FALSE(ls >> extra) << "not a triangle: " << line;
      c.faces.push_back(f);
      ++c.f;
      continue;
    } else if (key == "mtllib" || key == "usemtl") {
      std::string name;
      ls >> name;
      (key == "mtllib" ? c.mtllib : c.usemtl).push_back(name);
      continue;
    } else {
      ADD_FAILURE() << "unexpected OBJ line: " << line;
      continue;
    }
    EXPECT_FALSE(ls.fail()) << "bad numbers in: " << line;
  }
  return c;
}

/// Parses a .vtu or .pvd with python3's xml.etree and returns what it found as JSON: the
/// sizes the file declares and every DataArray's values, or the collection's data sets. An
/// ill-formed file makes the parser, and so the test, fail.
nlohmann::json parse_xml(const std::string& kind, const std::filesystem::path& file) {
  static const std::filesystem::path script = [] {
    const auto dir = test::fresh_dir("export_xml_checker");
    const auto p = dir / "xml_check.py";
    std::ofstream(p) << R"PY(import json, sys, xml.etree.ElementTree as ET
kind, path = sys.argv[1], sys.argv[2]
root = ET.parse(path).getroot()
if kind == 'vtu':
    grid = root.find('UnstructuredGrid')
    piece = grid.find('Piece')
    arrays = {}
    for section in ['PointData', 'CellData', 'Points', 'Cells']:
        for a in piece.find(section).findall('DataArray'):
            arrays[section + '/' + a.get('Name', '')] = {
                'type': a.get('type'),
                'components': int(a.get('NumberOfComponents', '1')),
                'values': [float(t) for t in (a.text or '').split()]}
    out = {'type': root.get('type'), 'points': int(piece.get('NumberOfPoints')),
           'cells': int(piece.get('NumberOfCells')), 'arrays': arrays,
           'time': float(grid.find('FieldData/DataArray').text)}
else:
    out = {'type': root.get('type'),
           'datasets': [{'timestep': float(d.get('timestep')), 'part': int(d.get('part')),
                         'file': d.get('file')} for d in root.iter('DataSet')]}
print(json.dumps(out))
)PY";
    return p;
  }();
  const auto r = test::run_command("python3 " + script.string() + " " + kind + " " + file.string());
  EXPECT_EQ(r.exit_code, 0) << file << ": " << r.err;
  if (r.exit_code != 0) return nlohmann::json::object();
  return nlohmann::json::parse(r.out);
}

/// Checks the declared sizes of a parsed VTU against its arrays: every DataArray holds
/// tuples × components values, and the cells are triangles indexing existing points.
void expect_consistent_vtu(const nlohmann::json& vtu, long points, long cells) {
  ASSERT_EQ(vtu.value("type", ""), "UnstructuredGrid");
  EXPECT_EQ(vtu["points"].get<long>(), points);
  EXPECT_EQ(vtu["cells"].get<long>(), cells);
  const std::vector<std::tuple<std::string, long, int>> expected = {
      {"PointData/velocity", points, 3}, {"PointData/uv", points, 2},
      {"CellData/stress", cells, 3},     {"CellData/von_mises", cells, 1},
      {"CellData/layer", cells, 1},      {"Points/", points, 3},
      {"Cells/connectivity", cells, 3},  {"Cells/offsets", cells, 1},
      {"Cells/types", cells, 1}};
  ASSERT_EQ(vtu["arrays"].size(), expected.size());
  for (const auto& [name, tuples, comps] : expected) {
    ASSERT_TRUE(vtu["arrays"].contains(name)) << name;
    const auto& a = vtu["arrays"][name];
    EXPECT_EQ(a["values"].size(), static_cast<std::size_t>(tuples * comps)) << name;
    // Connectivity is a flat list of 3 indices per cell, not a 3-component array.
    EXPECT_EQ(a["components"].get<int>(), name == "Cells/connectivity" ? 1 : comps) << name;
  }
  for (double t : vtu["arrays"]["Cells/types"]["values"]) EXPECT_EQ(t, 5.0);
  for (double i : vtu["arrays"]["Cells/connectivity"]["values"]) {
    EXPECT_GE(i, 0);
    EXPECT_LT(i, points);
  }
  const auto& offsets = vtu["arrays"]["Cells/offsets"]["values"];
  for (std::size_t f = 0; f < offsets.size(); ++f)
    EXPECT_EQ(offsets[f].get<double>(), 3.0 * (f + 1));
}

TEST(VonMises, MatchesKnownPlaneStressStates) {
  EXPECT_NEAR(plane_stress_von_mises(Vec3(2e5, 0, 0)), 2e5, 1e-9);                   // uniaxial
  EXPECT_NEAR(plane_stress_von_mises(Vec3(0, 0, 1e5)), std::sqrt(3.0) * 1e5, 1e-6);  // pure shear
  EXPECT_NEAR(plane_stress_von_mises(Vec3(1e5, 1e5, 0)), 1e5, 1e-9);                 // equibiaxial
  EXPECT_EQ(plane_stress_von_mises(Vec3::Zero()), 0.0);
  // Rotating the material frame by 30° changes the components but not the invariant.
  const Mat2 s = (Mat2() << 3e5, 2e5, 2e5, 1e5).finished();
  const Mat2 R = Eigen::Rotation2Dd(M_PI / 6).toRotationMatrix();
  const Mat2 r = R * s * R.transpose();
  EXPECT_GT(std::abs(r(0, 1) - s(0, 1)), 1e4);
  EXPECT_NEAR(plane_stress_von_mises(Vec3(r(0, 0), r(1, 1), r(0, 1))),
              plane_stress_von_mises(Vec3(3e5, 1e5, 2e5)), 1e-6);
}

TEST(ObjExport, WritesEveryNodeFaceAndNormalisedTextureCoordinate) {
  const LayerFrame fr = square_frame();
  const std::string text =
      encode_layer_obj(fr, "layer3.mtl", "lamina_layer3", Vec2(1.0, 2.0), Vec2(0.2, 0.1));
  const ObjCounts c = parse_obj(text);
  EXPECT_EQ(c.v, 4);
  EXPECT_EQ(c.vt, 4);
  EXPECT_EQ(c.f, 2);
  EXPECT_EQ(c.vn, 0);
  EXPECT_EQ(c.mtllib, std::vector<std::string>{"layer3.mtl"});
  EXPECT_EQ(c.usemtl, std::vector<std::string>{"lamina_layer3"});
  // The material-space box maps onto the unit square, corner to corner.
  const std::vector<Vec2> corners = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR((c.texcoords[i] - corners[i]).norm(), 0, 1e-8) << i;
    EXPECT_NEAR((c.positions[i] - fr.x.row(i).transpose()).norm(), 0, 1e-9) << i;
  }
  for (int f = 0; f < 2; ++f)
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(c.faces[f][k].first, fr.faces(f, k) + 1);
      EXPECT_EQ(c.faces[f][k].second, fr.faces(f, k) + 1);
    }
}

TEST(ObjExport, MtlCarriesTheLayerColour) {
  const std::string mtl = encode_layer_mtl("lamina_layer0", Vec3(0.95, 0.9, 0.8));
  EXPECT_NE(mtl.find("newmtl lamina_layer0\n"), std::string::npos) << mtl;
  EXPECT_NE(mtl.find("\nKd 0.95 0.9 0.8\n"), std::string::npos) << mtl;
}

TEST(VtuExport, IsWellFormedWithTheDeclaredSizesAndFields) {
  const LayerFrame fr = square_frame();
  const auto dir = test::fresh_dir("vtu_export");
  write_file_atomic(dir / "square.vtu", encode_layer_vtu(fr, 2, 0.25));
  const nlohmann::json vtu = parse_xml("vtu", dir / "square.vtu");
  expect_consistent_vtu(vtu, 4, 2);
  EXPECT_EQ(vtu["time"].get<double>(), 0.25);
  const auto& a = vtu["arrays"];
  EXPECT_EQ(a["CellData/stress"]["values"][3].get<double>(), 3e5);
  EXPECT_EQ(a["CellData/stress"]["values"][5].get<double>(), 2e5);
  EXPECT_NEAR(a["CellData/von_mises"]["values"][1].get<double>(), std::sqrt(19e10), 1e-3);
  EXPECT_EQ(a["CellData/layer"]["values"][1].get<double>(), 2.0);
  EXPECT_EQ(a["PointData/velocity"]["values"][8].get<double>(), -1.0);
  EXPECT_EQ(a["PointData/uv"]["values"][4].get<double>(), 1.2);
  EXPECT_EQ(a["Points/"]["values"][8].get<double>(), 0.55);
  EXPECT_EQ(a["Cells/connectivity"]["values"][5].get<double>(), 3.0);
}

TEST(VtuExport, EmptyLayerIsStillWellFormed) {
  LayerFrame fr;
  const auto dir = test::fresh_dir("vtu_export_empty");
  write_file_atomic(dir / "empty.vtu", encode_layer_vtu(fr, 0, 0.0));
  expect_consistent_vtu(parse_xml("vtu", dir / "empty.vtu"), 0, 0);
}

TEST(PvdCollection, ListsEveryFileWithItsTimeAndLayer) {
  PvdCollection pvd;
  pvd.add(0.0, 0, "vtu/layer0_00000.vtu");
  pvd.add(0.0, 1, "vtu/layer1_00000.vtu");
  pvd.add(1.0 / 30, 0, "vtu/layer0_00001.vtu");
  pvd.add(1.0 / 30, 1, "vtu/a&b\".vtu");
  EXPECT_EQ(pvd.size(), 4u);
  const auto dir = test::fresh_dir("pvd_collection");
  write_file_atomic(dir / "run.pvd", pvd.encode());
  const nlohmann::json j = parse_xml("pvd", dir / "run.pvd");
  EXPECT_EQ(j.value("type", ""), "Collection");
  ASSERT_EQ(j["datasets"].size(), 4u);
  EXPECT_EQ(j["datasets"][1]["file"], "vtu/layer1_00000.vtu");
  EXPECT_EQ(j["datasets"][1]["part"], 1);
  EXPECT_NEAR(j["datasets"][2]["timestep"].get<double>(), 1.0 / 30, 1e-9);
  EXPECT_EQ(j["datasets"][3]["file"], "vtu/a&b\".vtu") << "attribute characters are escaped";
}

TEST(RunFolderExport, WritesObjMtlOnceAndVtuIntoTheirFolders) {
  const auto dir = test::fresh_dir("run_folder_export") / "run";
  const RunFolder folder = RunFolder::create(dir, false);
  EXPECT_FALSE(std::filesystem::exists(dir / "obj")) << "made only when the format is asked for";
  EXPECT_FALSE(std::filesystem::exists(dir / "vtu"));
  const LayerFrame fr = square_frame();
  const Vec3 color(0.2, 0.4, 0.6);
  EXPECT_EQ(folder.write_layer_obj(1, 0, fr, color, Vec2(1, 2), Vec2(0.2, 0.1)),
            (std::vector<std::string>{"obj/layer1_00000.obj", "obj/layer1.mtl"}));
  EXPECT_EQ(folder.write_layer_obj(1, 7, fr, color, Vec2(1, 2), Vec2(0.2, 0.1)),
            std::vector<std::string>{"obj/layer1_00007.obj"});
  EXPECT_TRUE(std::filesystem::exists(dir / "obj/layer1_00007.obj"));
  EXPECT_EQ(read_file(dir / "obj/layer1.mtl"), encode_layer_mtl("lamina_layer1", color));
  EXPECT_EQ(folder.write_layer_vtu(1, 7, 0.5, fr), "vtu/layer1_00007.vtu");
  EXPECT_EQ(read_file(dir / "vtu/layer1_00007.vtu"), encode_layer_vtu(fr, 1, 0.5));
  PvdCollection pvd;
  pvd.add(0.5, 1, "vtu/layer1_00007.vtu");
  folder.write_pvd(pvd);
  EXPECT_EQ(read_file(dir / "lamina.pvd"), pvd.encode());
}

TEST(ExportRun, StretchWritesObjVtuAndPvdMatchingThePly) {
  const auto out = test::fresh_dir("export_run") / "stretch";
  const auto r = test::run_command(
      test::lamina_binary() + " run " + (test::source_dir() / "scenes/stretch.json").string() +
      " --frames 2 --progress none --set 'output.formats=[\"ply\",\"obj\",\"vtu\"]' -o " +
      out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;

  // The manifest lists the new files frame by frame; the MTL once, with frame 0.
  const auto manifest = nlohmann::json::parse(read_file(out / "manifest.json"));
  ASSERT_EQ(manifest["frames"].size(), 3u);
  for (int f = 0; f <= 2; ++f) {
    const auto& files = manifest["frames"][f]["files"];
    const std::string d = frame_digits(f);
    auto listed = [&](const std::string& name) {
      return std::find(files.begin(), files.end(), name) != files.end();
    };
    EXPECT_TRUE(listed("frames/layer0_" + d + ".ply")) << files.dump();
    EXPECT_TRUE(listed("obj/layer0_" + d + ".obj")) << files.dump();
    EXPECT_TRUE(listed("vtu/layer0_" + d + ".vtu")) << files.dump();
    EXPECT_EQ(listed("obj/layer0.mtl"), f == 0) << files.dump();
    for (const auto& name : files)
      EXPECT_TRUE(std::filesystem::exists(out / name.get<std::string>())) << name;
  }
  const std::string mtl = read_file(out / "obj/layer0.mtl");
  EXPECT_NE(mtl.find("Kd 0.95 0.9 0.8\n"), std::string::npos) << mtl;

  // The collection lists every VTU with its frame's time.
  const nlohmann::json pvd = parse_xml("pvd", out / "lamina.pvd");
  ASSERT_EQ(pvd["datasets"].size(), 3u);
  for (int f = 0; f <= 2; ++f) {
    EXPECT_EQ(pvd["datasets"][f]["file"], "vtu/layer0_" + frame_digits(f) + ".vtu");
    EXPECT_EQ(pvd["datasets"][f]["part"], 0);
    EXPECT_NEAR(pvd["datasets"][f]["timestep"].get<double>(), f / 30.0, 1e-9);
  }

  // Each frame's OBJ and VTU hold the PLY's mesh.
  for (int f = 0; f <= 2; ++f) {
    SCOPED_TRACE("frame " + std::to_string(f));
    const std::string d = frame_digits(f);
    const LayerFrame ply = read_layer_ply(out / ("frames/layer0_" + d + ".ply"));
    ASSERT_GT(ply.x.rows(), 0);
    const ObjCounts obj = parse_obj(read_file(out / ("obj/layer0_" + d + ".obj")));
    EXPECT_EQ(obj.v, ply.x.rows());
    EXPECT_EQ(obj.vt, ply.x.rows());
    EXPECT_EQ(obj.f, ply.faces.rows());
    EXPECT_EQ(obj.mtllib, std::vector<std::string>{"layer0.mtl"});
    for (const auto& t : obj.texcoords) {
      EXPECT_GE(t.minCoeff(), 0.0);
      EXPECT_LE(t.maxCoeff(), 1.0);
    }
    for (const auto& face : obj.faces)
      for (const auto& [a, b] : face) {
        EXPECT_GE(a, 1);
        EXPECT_LE(a, obj.v);
        EXPECT_EQ(a, b);
      }
    // PLY positions are floats: agreement to float precision.
    for (Eigen::Index i = 0; i < ply.x.rows(); i += 17)
      EXPECT_NEAR((obj.positions[i] - ply.x.row(i).transpose()).norm(), 0, 1e-6) << i;

    const nlohmann::json vtu = parse_xml("vtu", out / ("vtu/layer0_" + d + ".vtu"));
    expect_consistent_vtu(vtu, static_cast<long>(ply.x.rows()),
                          static_cast<long>(ply.faces.rows()));
    EXPECT_NEAR(vtu["time"].get<double>(), f / 30.0, 1e-9);
    const auto& stress = vtu["arrays"]["CellData/stress"]["values"];
    for (Eigen::Index k = 0; k < ply.faces.rows(); k += 7)
      EXPECT_NEAR(stress[3 * k].get<double>(), ply.stress(k, 0),
                  1e-6 * std::abs(ply.stress(k, 0)) + 1e-3)
          << k;
  }
  // The strip is pulled, so by frame 2 there is stress to look at.
  const LayerFrame last = read_layer_ply(out / "frames/layer0_00002.ply");
  EXPECT_GT(last.stress.cwiseAbs().maxCoeff(), 1.0);
}

TEST(ExportRun, PlyOnlyRunMakesNoObjOrVtuFolders) {
  const auto out = test::fresh_dir("export_run_ply_only") / "stretch";
  const auto r = test::run_command(test::lamina_binary() + " run " +
                                   (test::source_dir() / "scenes/stretch.json").string() +
                                   " --frames 1 --progress none -o " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out / "frames/layer0_00001.ply"));
  EXPECT_FALSE(std::filesystem::exists(out / "obj"));
  EXPECT_FALSE(std::filesystem::exists(out / "vtu"));
  EXPECT_FALSE(std::filesystem::exists(out / "lamina.pvd"));
}

TEST(ObjExport, ATexturedMtlMapsTheImageOverAWhiteDiffuse) {
  const std::string mtl =
      encode_layer_mtl("lamina_layer1", Vec3(0.2, 0.3, 0.4), "../textures/layer1.png");
  EXPECT_NE(mtl.find("\nKd 1 1 1\n"), std::string::npos) << mtl;
  EXPECT_NE(mtl.find("\nmap_Kd ../textures/layer1.png\n"), std::string::npos) << mtl;
  EXPECT_EQ(encode_layer_mtl("lamina_layer1", Vec3(0.2, 0.3, 0.4)).find("map_Kd"),
            std::string::npos);
}

// A two-layer strip whose lower layer carries a 4×2 colour image over 0.05 m × 0.1 m.
std::string textured_scene(const std::filesystem::path& image) {
  return R"({"version": 1, "name": "textured", "time": {"frames": 1, "substeps": 2},
    "materials": {"paper": {}},
    "sheet": {"size": [0.2, 0.1],
              "layers": [{"material": "paper"},
                         {"material": "paper",
                          "texture": {"image": ")" +
         image.string() + R"(", "size": [0.05, 0.1]}}]},
    "mesh": {"max_edge": 0.05, "min_edge": 0.05},
    "handles": [{"region": {"box": [[0, 0], [0.02, 0.1]]}}],
    "output": {"formats": ["ply", "obj"]}})";
}

TEST(ExportRun, ALayerTextureIsCopiedIntoTheRunAndMappedByItsOwnSize) {
  const auto dir = test::fresh_dir("export_texture");
  Image img(4, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      std::uint8_t* p = img.at(x, y);
      p[0] = static_cast<std::uint8_t>(60 * x), p[1] = static_cast<std::uint8_t>(200 * y);
      p[2] = 77;
    }
  write_png(dir / "tex.png", img);
  write_file_atomic(dir / "scene.json", textured_scene(dir / "tex.png"));
  const auto out = dir / "out";
  const auto r = test::run_command(test::lamina_binary() + " run " + (dir / "scene.json").string() +
                                   " --progress none -o " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;

  // The run keeps its own copy, pixel for pixel, so the folder renders anywhere.
  ASSERT_TRUE(std::filesystem::exists(out / "textures/layer1.png"));
  EXPECT_FALSE(std::filesystem::exists(out / "textures/layer0.png"));
  EXPECT_EQ(read_png(out / "textures/layer1.png").rgb, img.rgb);
  const std::string mtl = read_file(out / "obj/layer1.mtl");
  EXPECT_NE(mtl.find("\nmap_Kd ../textures/layer1.png\n"), std::string::npos) << mtl;
  EXPECT_EQ(read_file(out / "obj/layer0.mtl").find("map_Kd"), std::string::npos);

  // Texture coordinates: layer 1's are u / 0.05, v / 0.1 (repeating past 1); layer 0's span
  // the sheet's box, [0, 1].
  for (int layer = 0; layer < 2; ++layer) {
    const std::string stem = "layer" + std::to_string(layer) + "_00001";
    const LayerFrame ply = read_layer_ply(out / "frames" / (stem + ".ply"));
    const ObjCounts obj = parse_obj(read_file(out / "obj" / (stem + ".obj")));
    ASSERT_EQ(obj.vt, ply.uv.rows());
    double largest = 0.0;
    for (Eigen::Index i = 0; i < ply.uv.rows(); ++i) {
      const Vec2 want = layer == 1 ? Vec2(ply.uv(i, 0) / 0.05, ply.uv(i, 1) / 0.1)
                                   : Vec2(ply.uv(i, 0) / 0.2, ply.uv(i, 1) / 0.1);
      EXPECT_LT((obj.texcoords[static_cast<std::size_t>(i)] - want).norm(), 1e-6) << i;
      largest = std::max(largest, obj.texcoords[static_cast<std::size_t>(i)].x());
    }
    EXPECT_NEAR(largest, layer == 1 ? 4.0 : 1.0, 1e-6);
  }
}

TEST(ExportRun, ResumeWritesALostTextureCopyAgain) {
  const auto dir = test::fresh_dir("export_texture_resume");
  Image img(2, 2);
  for (std::size_t k = 0; k < img.rgb.size(); ++k) img.rgb[k] = static_cast<std::uint8_t>(20 * k);
  write_png(dir / "tex.png", img);
  write_file_atomic(dir / "scene.json", textured_scene(dir / "tex.png"));
  const auto out = dir / "out";
  const auto run =
      test::run_command(test::lamina_binary() + " run " + (dir / "scene.json").string() +
                        " --progress none --checkpoint-every 1 -o " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::filesystem::remove(out / "textures/layer1.png");
  const auto resumed = test::run_command(test::lamina_binary() + " resume " + out.string() +
                                         " --frames 2 --progress none");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  ASSERT_TRUE(std::filesystem::exists(out / "textures/layer1.png"));
  EXPECT_EQ(read_png(out / "textures/layer1.png").rgb, img.rgb);
  EXPECT_TRUE(std::filesystem::exists(out / "frames/layer1_00002.ply"));
}

TEST(ExportRun, ALayerTextureThatIsNotAPngIsAnInvalidSceneAndTouchesNothing) {
  const auto dir = test::fresh_dir("export_bad_texture");
  write_file_atomic(dir / "tex.png", "not a png");
  write_file_atomic(dir / "scene.json", textured_scene(dir / "tex.png"));
  const auto out = dir / "out";
  std::filesystem::create_directories(out);
  write_file_atomic(out / "keep.txt", "earlier work");
  const auto r = test::run_command(test::lamina_binary() + " run " + (dir / "scene.json").string() +
                                   " --progress none --force -o " + out.string());
  EXPECT_EQ(r.exit_code, 65) << r.err;
  EXPECT_NE(r.err.find("/sheet/layers/1/texture/image"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(out / "keep.txt"), "earlier work");
  EXPECT_FALSE(std::filesystem::exists(out / "manifest.json"));
}

}  // namespace
}  // namespace lamina
