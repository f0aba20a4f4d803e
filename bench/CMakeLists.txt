find_package(benchmark REQUIRED)
# Every bench/*.cpp becomes build/bin/bench_<name>.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${bench_srcs})
  get_filename_component(stem ${src} NAME_WE)
  if(stem STREQUAL "models" AND NOT GG_HAVE_TORCH)
    continue()  # the embedding term needs LibTorch
  endif()
  add_executable(bench_${stem} ${src})
  target_include_directories(bench_${stem} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(bench_${stem} PRIVATE gg_serve gg_sim gg_body gg_batch gg_pipeline gg_guide gg_texture gg_eval gg_deform gg_render gg_io gg_geometry gg_mesh gg_core benchmark::benchmark)
endforeach()
if(TARGET bench_models)
  # The test encoder is built in C++ by tests/models/tiny_models.cpp (the one test file with torch).
  target_sources(bench_models PRIVATE ${PROJECT_SOURCE_DIR}/tests/models/tiny_models.cpp)
  target_link_libraries(bench_models PRIVATE gg_models torch)
  add_dependencies(bench_models gg_torch_plugin)  # found next to bench_models (build/bin)
endif()
