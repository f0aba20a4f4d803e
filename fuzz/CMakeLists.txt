# libFuzzer targets for the untrusted-input mesh readers (OBJ, PLY, glTF/GLB) (configure with -DGG_BUILD_FUZZ=ON and
# clang++). Each target compiles the reader and the few library sources it needs itself, all with
# ASan/UBSan and coverage instrumentation. fmt is used header-only here: clang 14 and GCC mangle
# some of libfmt's exported templates differently, so a GCC-built libfmt.so cannot be linked.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GG_BUILD_FUZZ needs clang++ (-DCMAKE_CXX_COMPILER=clang++)")
endif()

set(GG_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)

function(gg_fuzz_target name reader_src)
  add_executable(${name}
    ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp
    ${PROJECT_SOURCE_DIR}/src/gg/io/${reader_src}
    ${PROJECT_SOURCE_DIR}/src/gg/mesh/tri_mesh.cpp
    ${PROJECT_SOURCE_DIR}/src/gg/core/log.cpp
    ${PROJECT_SOURCE_DIR}/src/gg/core/atomic_file.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE GG_VERSION="${PROJECT_VERSION}")
  target_compile_options(${name} PRIVATE ${GG_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${GG_FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE Eigen3::Eigen fmt::fmt-header-only ${ARGN})
endfunction()

gg_fuzz_target(fuzz_obj obj.cpp tinyobjloader::tinyobjloader_double)
gg_fuzz_target(fuzz_ply ply.cpp)
gg_fuzz_target(fuzz_gltf gltf.cpp TinyGLTF::TinyGLTF ${OpenCV_LIBS} PNG::PNG JPEG::JPEG)
target_sources(fuzz_gltf PRIVATE ${PROJECT_SOURCE_DIR}/src/gg/io/image_io.cpp
  ${PROJECT_SOURCE_DIR}/src/gg/io/image_decode.cpp)
target_include_directories(fuzz_gltf SYSTEM PRIVATE ${STB_INCLUDE_DIR})
