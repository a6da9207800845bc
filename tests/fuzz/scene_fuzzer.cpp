// libFuzzer target for the scene parser: any bytes must either resolve to a Scene or be
// refused with a lamina::Error. Everything else aborts, so libFuzzer records the input:
// another exception type, a sanitizer report, a hang, or a resolved scene whose canonical
// form (scene_to_json) does not parse back to the same canonical form.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "lamina/core/error.hpp"
#include "lamina/scene/scene_io.hpp"

#ifndef LAMINA_FUZZ_SCENE_DIR
#error "define LAMINA_FUZZ_SCENE_DIR: the folder relative texture and mesh paths resolve in"
#endif

namespace {

[[noreturn]] void bug(const char* what, const std::string& detail) {
  std::fprintf(stderr, "scene_fuzzer: %s\n%s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string dir = LAMINA_FUZZ_SCENE_DIR;

  lamina::Scene scene;
  try {
    scene = lamina::parse_scene(text, "fuzz.json", dir);
  } catch (const lamina::Error&) {
    return 0;  // a refused scene is the expected outcome for most inputs
  } catch (const std::exception& e) {
    bug("parse_scene threw something other than lamina::Error", e.what());
  } catch (...) {
    bug("parse_scene threw a non-std exception", "");
  }

  // A resolved scene must survive its own canonical form unchanged.
  std::string first;
  try {
    first = lamina::scene_to_json(scene).dump(2);
  } catch (const std::exception& e) {
    bug("scene_to_json of a resolved scene threw", e.what());
  }
  std::string second;
  try {
    second = lamina::scene_to_json(lamina::parse_scene(first, "fuzz.json", dir)).dump(2);
  } catch (const std::exception& e) {
    bug("the canonical form of a resolved scene does not parse back", first + "\n" + e.what());
  }
  if (first != second) bug("the canonical form is not stable", first + "\n---\n" + second);
  return 0;
}
