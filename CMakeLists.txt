cmake_minimum_required(VERSION 3.22)
project(garmentgen VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(GG_WERROR "Treat warnings as errors" OFF)
option(GG_BUILD_TESTS "Build the unit tests" ON)
option(GG_BUILD_BENCH "Build the benchmarks" ON)
option(GG_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs photo)
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)

# SuiteSparse 5 ships no CMake package: find CHOLMOD by hand.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(gg_cholmod INTERFACE)
target_include_directories(gg_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(gg_cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # libcpp-httplib-dev

find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)

add_library(gg_warnings INTERFACE)
target_compile_options(gg_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-deprecated-declarations
  $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>)
if(GG_WERROR)
  target_compile_options(gg_warnings INTERFACE -Werror)
endif()

# One static library per module (src/gg/<module>), sources picked up by glob so that modules can
# grow without touching this file. Dependencies follow STYLE.md: core <- mesh <- geometry <- rest.
function(gg_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/gg/${name}/*.cpp)
  if(NOT srcs)  # a module that has only headers so far
    add_library(gg_${name} INTERFACE)
    target_include_directories(gg_${name} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(gg_${name} INTERFACE ${M_DEPS})
    return()
  endif()
  add_library(gg_${name} STATIC ${srcs})
  target_include_directories(gg_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(gg_${name} PUBLIC ${M_DEPS} PRIVATE gg_warnings)
endfunction()

gg_module(core DEPS Eigen3::Eigen TBB::tbb fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(gg_core PUBLIC GG_VERSION="${PROJECT_VERSION}")
gg_module(mesh DEPS gg_core)
gg_module(io DEPS gg_mesh ${OpenCV_LIBS} tinyobjloader::tinyobjloader_double TinyGLTF::TinyGLTF)
target_include_directories(gg_io SYSTEM INTERFACE ${STB_INCLUDE_DIR})
gg_module(geometry DEPS gg_mesh gg_cholmod)
target_include_directories(gg_geometry SYSTEM INTERFACE ${NANOFLANN_INCLUDE_DIR})
gg_module(render DEPS gg_geometry gg_io)
gg_module(deform DEPS gg_geometry gg_render gg_io)
gg_module(guide DEPS gg_geometry gg_io)
gg_module(texture DEPS gg_render gg_io)
gg_module(eval DEPS gg_deform gg_render gg_io)
gg_module(pipeline DEPS gg_eval gg_guide gg_texture gg_deform)
gg_module(sim DEPS gg_geometry gg_render gg_io)
gg_module(serve DEPS gg_pipeline gg_sim PkgConfig::HTTPLIB)

file(GLOB app_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/garmentgen/*.cpp)
add_executable(garmentgen ${app_srcs})
target_include_directories(garmentgen SYSTEM PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(garmentgen PRIVATE gg_serve gg_pipeline gg_guide gg_texture gg_eval gg_deform gg_render gg_io gg_geometry gg_mesh gg_core gg_warnings)

include(web/studio/studio.cmake)

if(GG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(GG_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
