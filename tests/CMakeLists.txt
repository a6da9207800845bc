find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per folder of tests/, linked to the modules it needs; every TEST
# becomes its own ctest entry.
# Files named *_slow.cpp go into a second executable whose tests carry the label "slow"
# (the Debug+sanitizer run skips them).
# A folder may set LAMINA_TIMEOUT_<folder> (seconds, release build) to give each of its
# ctest entries a TIMEOUT, so that a hang fails the entry instead of blocking the run; the
# sanitizer build runs about ten times slower and gets ten times as long.
# The helpers every test executable shares (tests/support/test_support.*), compiled once.
add_library(lamina_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
target_include_directories(lamina_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lamina_test_support PUBLIC Eigen3::Eigen)
target_compile_definitions(lamina_test_support PRIVATE
  LAMINA_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  LAMINA_BINARY="$<TARGET_FILE:lamina_cli>"
  LAMINA_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")

function(lamina_test_exe name prefix label timeout srcs)
  add_executable(${name} ${srcs})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN} lamina_test_support GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    LAMINA_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    LAMINA_BINARY="$<TARGET_FILE:lamina_cli>"
    LAMINA_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")
  set(props LABELS "${label}")
  # ctest -j starts the dearest tests first (COST), so that the long ones do not run alone
  # at the end of the suite; a fresh clone has no timings of earlier runs to go by.
  if(label STREQUAL "slow")
    list(APPEND props COST 10)
  endif()
  if(timeout)
    if(LAMINA_SANITIZE)
      math(EXPR timeout "${timeout} * 10")
    endif()
    list(APPEND props TIMEOUT ${timeout})
  endif()
  gtest_discover_tests(${name} TEST_PREFIX "${prefix}" DISCOVERY_TIMEOUT 60
                       PROPERTIES ${props})
endfunction()

function(lamina_test_dir dir)
  file(GLOB all CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  set(fast "")
  set(slow "")
  foreach(f ${all})
    if(f MATCHES "_slow\\.cpp$")
      list(APPEND slow ${f})
    else()
      list(APPEND fast ${f})
    endif()
  endforeach()
  set(timeout "${LAMINA_TIMEOUT_${dir}}")
  if(fast)
    lamina_test_exe(test_${dir} "${dir}." fast "${timeout}" "${fast}" ${ARGN})
  endif()
  # The sanitizer build runs no slow test (CMakePresets.json), so it does not build them.
  if(slow AND NOT LAMINA_SANITIZE)
    lamina_test_exe(test_${dir}_slow "${dir}." slow "${timeout}" "${slow}" ${ARGN})
  endif()
endfunction()

# Random cuts and refinements once hung (issue 9); each geometry test must finish in 120 s.
set(LAMINA_TIMEOUT_geometry 120)

lamina_test_dir(core lamina_core)
lamina_test_dir(geometry lamina_triangulation lamina_mesh)
lamina_test_dir(mesh lamina_mesh)
lamina_test_dir(scene lamina_scene)
lamina_test_dir(physics lamina_physics)
lamina_test_dir(fracture lamina_fracture lamina_triangulation)
lamina_test_dir(remesh lamina_remesh lamina_triangulation)
lamina_test_dir(sim lamina_sim)
lamina_test_dir(io lamina_io lamina_sim)
lamina_test_dir(render lamina_render lamina_sim)
lamina_test_dir(app lamina_sim)
lamina_test_dir(sweep lamina_sweep)

# Tests that run the command line need the binary built first.
foreach(t test_app test_app_slow test_render test_io)
  if(TARGET ${t})
    add_dependencies(${t} lamina_cli)
  endif()
endforeach()

# The tests of whole runs check the output folder with the suite's own contract checker.
foreach(t test_app test_app_slow)
  if(TARGET ${t})
    target_sources(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support/output_contract.cpp)
  endif()
endforeach()

# The modules include only the layers below them (docs/architecture.md).
add_test(NAME layers.ModulesIncludeOnlyTheLayersBelow
         COMMAND python3 ${CMAKE_SOURCE_DIR}/scripts/check-layers ${CMAKE_SOURCE_DIR}/src/lamina)
set_tests_properties(layers.ModulesIncludeOnlyTheLayersBelow PROPERTIES LABELS fast TIMEOUT 60)

# libFuzzer on the scene parser for a bounded time. The script builds the fuzzer with clang
# (the suite itself may use g++), so the timeout covers a build from scratch as well.
add_test(NAME fuzz.scene_parser COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz-scene 30)
# It takes 3-4 min (most of it compiling), so it starts before every other test.
set_tests_properties(fuzz.scene_parser PROPERTIES LABELS slow TIMEOUT 900 COST 1000)

# In the sanitizer build: a memory error and an undefined behaviour must each stop a program
# with a report (never print and carry on), and a clean run must still pass.
if(LAMINA_SANITIZE)
  add_executable(sanitizer_tripwire ${CMAKE_CURRENT_SOURCE_DIR}/sanitizer/tripwire.cpp)
  add_test(NAME sanitizer.HeapOverflowIsReportedAndFatal COMMAND sanitizer_tripwire heap)
  set_tests_properties(sanitizer.HeapOverflowIsReportedAndFatal PROPERTIES LABELS fast
    PASS_REGULAR_EXPRESSION "AddressSanitizer: heap-buffer-overflow" FAIL_REGULAR_EXPRESSION "survived")
  add_test(NAME sanitizer.SignedOverflowIsReportedAndFatal COMMAND sanitizer_tripwire overflow)
  set_tests_properties(sanitizer.SignedOverflowIsReportedAndFatal PROPERTIES LABELS fast
    PASS_REGULAR_EXPRESSION "runtime error: signed integer overflow" FAIL_REGULAR_EXPRESSION "survived")
  add_test(NAME sanitizer.CleanProgramPasses COMMAND sanitizer_tripwire none)
  set_tests_properties(sanitizer.CleanProgramPasses PROPERTIES LABELS fast
    PASS_REGULAR_EXPRESSION "^survived")
endif()

# The Python module's tests and the sweeps' (pytest, tests/python/test_*.py, one ctest entry
# a file), with the interpreter the module is built for and the module from this build. The
# sanitizer build has no module (CMakeLists.txt) and so none of these.
if(LAMINA_PYTHON)
  file(GLOB lamina_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(file ${lamina_python_tests})
    get_filename_component(stem ${file} NAME_WE)
    string(REGEX REPLACE "^test_" "" name ${stem})
    add_test(NAME python.${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file})
    set_tests_properties(python.${name} PROPERTIES LABELS fast TIMEOUT 300 ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;LAMINA_BINARY=$<TARGET_FILE:lamina_cli>;LAMINA_SOURCE_DIR=${CMAKE_SOURCE_DIR};LAMINA_TEST_TMP=${CMAKE_BINARY_DIR}/test-tmp/python;LAMINA_BUILD_DIR=${CMAKE_BINARY_DIR};LAMINA_PYTHON_INSTALL_DIR=${LAMINA_PYTHON_INSTALL_DIR}")
  endforeach()
  # The example of docs/python.md runs as it is shown.
  add_test(NAME python.example_steer_and_tear
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/examples/steer_and_tear.py
                   ${CMAKE_BINARY_DIR}/test-tmp/python/example)
  set_tests_properties(python.example_steer_and_tear PROPERTIES LABELS fast TIMEOUT 120
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
endif()

# The Blender import script, run inside Blender on a two-layer run (scripts/install-deps
# installs Blender; a missing one fails the test rather than skipping it).
find_program(LAMINA_BLENDER blender)
if(NOT LAMINA_BLENDER)
  set(LAMINA_BLENDER blender)
endif()
add_test(NAME blender.ImportShowsEveryLayerAndFrame
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blender/import_test.sh $<TARGET_FILE:lamina_cli>
                 ${CMAKE_CURRENT_SOURCE_DIR}/scenes/rich.json
                 ${CMAKE_BINARY_DIR}/test-tmp/blender_rich ${LAMINA_BLENDER})
set_tests_properties(blender.ImportShowsEveryLayerAndFrame PROPERTIES LABELS fast TIMEOUT 300)
