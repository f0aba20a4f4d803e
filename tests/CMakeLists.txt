find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module folder: tests/<module>/*.cpp -> gg_test_<module>.
function(gg_test_module name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(gg_test_${name} ${srcs})
  target_include_directories(gg_test_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(gg_test_${name} PRIVATE gg_${name} ${ARGN} GTest::gtest_main gg_warnings)
  target_compile_definitions(gg_test_${name} PRIVATE GG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(gg_test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endfunction()

gg_test_module(core)
gg_test_module(mesh)
gg_test_module(io)
gg_test_module(geometry)
gg_test_module(render)
gg_test_module(deform gg_eval)
gg_test_module(eval)
gg_test_module(guide)
gg_test_module(texture gg_eval)
gg_test_module(pipeline)
find_package(ZLIB REQUIRED)
gg_test_module(body ZLIB::ZLIB)
gg_test_module(sim)
gg_test_module(batch)
# The batch tests also run the real binary (local batches, kill and resume) and, with label slurm,
# a real single-node Slurm started by tests/batch/slurm_test.sh.
target_compile_definitions(gg_test_batch PRIVATE GG_CLI_PATH="$<TARGET_FILE:garmentgen>")
add_dependencies(gg_test_batch garmentgen)
add_test(NAME batch.slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch/slurm_test.sh $<TARGET_FILE:garmentgen>)
set_tests_properties(batch.slurm PROPERTIES LABELS "slurm;batch" SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL ON)
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
if(cli_srcs)
  add_executable(gg_test_cli ${cli_srcs})
  target_include_directories(gg_test_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(gg_test_cli PRIVATE gg_pipeline gg_guide gg_texture gg_eval gg_io gg_mesh GTest::gtest_main gg_warnings)
  target_compile_definitions(gg_test_cli PRIVATE GG_CLI_PATH="$<TARGET_FILE:garmentgen>"
    GG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GG_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
  add_dependencies(gg_test_cli garmentgen)
  if(GG_HAVE_TORCH)
    target_compile_definitions(gg_test_cli PRIVATE GG_HAVE_TORCH=1)
  endif()
  gtest_discover_tests(gg_test_cli DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)
endif()
# The LibTorch models (label models), only with LibTorch: tiny TorchScript models are built by
# tests/models/tiny_models.cpp, the one test file that includes torch.
if(GG_HAVE_TORCH)
  gg_test_module(models gg_pipeline)
  target_link_libraries(gg_test_models PRIVATE torch)
  # ImageEncoder & co. load the plug-in found next to the test binary (build/bin), as the CLI does;
  # Libraries the loader must refuse: another interface version, another build, no entry point.
  add_library(gg_test_wrong_abi_plugin MODULE ${CMAKE_CURRENT_SOURCE_DIR}/models/plugin/wrong_abi_plugin.cpp)
  target_compile_definitions(gg_test_wrong_abi_plugin PRIVATE GG_TEST_PLUGIN_ABI=9999u)
  add_library(gg_test_other_build_plugin MODULE ${CMAKE_CURRENT_SOURCE_DIR}/models/plugin/wrong_abi_plugin.cpp)
  target_compile_definitions(gg_test_other_build_plugin PRIVATE GG_TEST_PLUGIN_ABI=1u)
  add_library(gg_test_no_entry_plugin MODULE ${CMAKE_CURRENT_SOURCE_DIR}/models/plugin/no_entry_plugin.cpp)
  foreach(bad wrong_abi other_build no_entry)
    target_link_libraries(gg_test_${bad}_plugin PRIVATE gg_warnings)
    set_target_properties(gg_test_${bad}_plugin PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    add_dependencies(gg_test_models gg_test_${bad}_plugin)
  endforeach()
  target_compile_definitions(gg_test_models PRIVATE GG_CLI_PATH="$<TARGET_FILE:garmentgen>"
    GG_TORCH_PLUGIN_PATH="$<TARGET_FILE:gg_torch_plugin>"
    GG_WRONG_ABI_PLUGIN_PATH="$<TARGET_FILE:gg_test_wrong_abi_plugin>"
    GG_OTHER_BUILD_PLUGIN_PATH="$<TARGET_FILE:gg_test_other_build_plugin>"
    GG_NO_ENTRY_PLUGIN_PATH="$<TARGET_FILE:gg_test_no_entry_plugin>")
  add_dependencies(gg_test_models garmentgen gg_torch_plugin)
endif()
gg_test_module(serve)
if(TARGET gg_test_serve)
  target_compile_definitions(gg_test_serve PRIVATE GG_CLI_PATH="$<TARGET_FILE:garmentgen>")
  add_dependencies(gg_test_serve garmentgen)
endif()
# The studio page in a real browser (Playwright + Debian chromium, see tests/serve/studio_browser.mjs).
# It fails, never skips, when node, chromium or playwright-core are missing.
add_test(NAME studio_browser
  COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/serve/studio_browser.mjs $<TARGET_FILE:garmentgen>
          ${PROJECT_SOURCE_DIR}/tools ${CMAKE_BINARY_DIR}/web/studio ${CMAKE_BINARY_DIR}/studio-browser-out)
# Alone: it measures the frame rate the page receives, which other tests on the same cores would take.
set_tests_properties(studio_browser PROPERTIES LABELS "serve;browser" TIMEOUT 300 RUN_SERIAL ON)
# Blender imports generate's OBJ and GLB as a user would (tools/blender_import_check.py); Blender
# is in the Makefile's DEB_PACKAGES, and the test is only defined where it is installed.
find_program(GG_BLENDER blender)
if(GG_BLENDER)
  add_test(NAME blender_import
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/blender_import_test.sh $<TARGET_FILE:garmentgen>
            ${GG_BLENDER} ${PROJECT_SOURCE_DIR}/tools/blender_import_check.py)
  set_tests_properties(blender_import PROPERTIES LABELS "blender;pipeline" TIMEOUT 300)
endif()
gg_test_module(templates gg_eval gg_sim gg_geometry)
