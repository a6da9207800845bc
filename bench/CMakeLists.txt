find_package(benchmark REQUIRED)
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(bench_srcs)
  add_executable(lamina_bench ${bench_srcs})
  target_link_libraries(lamina_bench PRIVATE lamina benchmark::benchmark)
  target_compile_definitions(lamina_bench PRIVATE LAMINA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

# Figure 4: ms per frame and triangles of an adaptive run and its dense baseline
# (scripts/refinement-comparison runs both and calls it).
add_executable(lamina_figure4 ${CMAKE_CURRENT_SOURCE_DIR}/figure4/figure4.cpp)
target_link_libraries(lamina_figure4 PRIVATE lamina)
target_include_directories(lamina_figure4 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
