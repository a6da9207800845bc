// read_obj lives in geometry/ but is tested here: tests/geometry links the CGAL module, and
// physics is the module that consumes the meshes.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "lamina/core/error.hpp"
#include "lamina/geometry/obj_reader.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

std::filesystem::path write_file(const std::string& test, const std::string& text) {
  const std::filesystem::path path = test::fresh_dir("obj_reader_" + test) / "mesh.obj";
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

/// Runs read_obj on `text` and returns the error it throws (fails if it does not throw).
Error read_error(const std::string& test, const std::string& text) {
  const std::filesystem::path path = write_file(test, text);
  try {
    read_obj(path);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "read_obj accepted " << text;
  return Error(ErrorKind::Simulation, "", "");
}

TEST(ObjReader, ReadsEveryCornerFormAndNegativeIndices) {
  const std::string text =
      "# a comment line\r\n"
      "o thing\n"
      "v 0 0 0\n"
      "v 1 0 0   # trailing comment\n"
      "v 1 1 0 1.0\n"
      "v 0 1 0 0.5 0.5 0.5\n"
      "vt 0 0\n"
      "vn 0 0 1\n"
      "\n"
      "f 1 2 3\n"
      "f 1/1 3/1 4/1\n"
      "f 1//1 2//1 4//1\r\n"
      "f 2/1/1 3/1/1 4/1/1\n"
      "f -4 -3 -1\n"
      "s off\n"
      "usemtl paper\n";
  const TriangleSoup soup = read_obj(write_file("forms", text));
  ASSERT_EQ(soup.V.rows(), 4);
  ASSERT_EQ(soup.F.rows(), 5);
  EXPECT_EQ(soup.V.row(2), Eigen::RowVector3d(1, 1, 0));
  EXPECT_EQ(soup.V.row(3), Eigen::RowVector3d(0, 1, 0));
  const int expected[5][3] = {{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}, {0, 1, 3}};
  for (int f = 0; f < 5; ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(soup.F(f, k), expected[f][k]) << "face " << f;
}

TEST(ObjReader, FanTriangulatesPolygonsAndJoinsContinuations) {
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\n"
      "f 1 2 3 4\n"
      "f 1 2 \\\n 3 4 5\n";
  const TriangleSoup soup = read_obj(write_file("fan", text));
  ASSERT_EQ(soup.F.rows(), 2 + 3);
  const int expected[5][3] = {{0, 1, 2}, {0, 2, 3}, {0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
  for (int f = 0; f < 5; ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(soup.F(f, k), expected[f][k]) << "face " << f;
}

TEST(ObjReader, AllowsFacesBeforeTheirVertices) {
  const TriangleSoup soup = read_obj(write_file("forward", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"));
  ASSERT_EQ(soup.F.rows(), 1);
  EXPECT_EQ(soup.F(0, 2), 2);
}

TEST(ObjReader, MissingFileIsMissingInput) {
  const std::filesystem::path path = test::fresh_dir("obj_reader_missing") / "nope.obj";
  try {
    read_obj(path);
    FAIL() << "no error for a missing file";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::MissingInput);
    EXPECT_EQ(e.where(), path.string());
  }
}

TEST(ObjReader, MalformedContentNamesFileAndLine) {
  struct Case {
    const char* name;
    const char* text;
    int line;
  };
  const Case cases[] = {
      {"short_vertex", "v 0 0 0\nv 1 0\n", 2},
      {"bad_number", "v 0 0 0\n\nv 1 zero 0\n", 3},
      {"nan", "v 0 0 nan\n", 1},
      {"two_corners", "v 0 0 0\nv 1 0 0\nf 1 2\n", 3},
      {"zero_index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4},
      {"bad_corner", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/x 2 3\n", 4},
      {"too_many_slashes", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n", 4},
      {"dangling_slash", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/ 2 3\n", 4},
      {"past_the_first", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n", 3},
      {"out_of_range", "v 0 0 0\nv 1 0 0\nv 0 1 0\n# x\nf 1 2 4\n", 5},
  };
  for (const Case& c : cases) {
    const Error e = read_error(c.name, c.text);
    EXPECT_EQ(e.kind(), ErrorKind::InvalidScene) << c.name;
    const std::string path = (std::filesystem::path(LAMINA_TEST_TMP) /
                              ("obj_reader_" + std::string(c.name)) / "mesh.obj")
                                 .string();
    EXPECT_EQ(e.where(), path + ":" + std::to_string(c.line)) << c.name << ": " << e.what();
  }
}

TEST(ObjReader, NoFacesIsAnError) {
  const Error e = read_error("empty", "v 0 0 0\n# nothing else\n");
  EXPECT_EQ(e.kind(), ErrorKind::InvalidScene);
  EXPECT_NE(std::string(e.what()).find("no faces"), std::string::npos);
}

}  // namespace
}  // namespace lamina
