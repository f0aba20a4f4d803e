# The optional LibTorch support (GG_WITH_TORCH, see CMakeLists.txt), in two parts:
# - gg_models: the model module garmentgen links (embedding loss, evaluate's metrics, the ImageEncoder
#   and ImagePairMetric front ends, the plug-in loader). No torch in it.
# - gg_torch_plugin: garmentgen-torch.so, the one library that links LibTorch (src/gg/models/torch/),
#   loaded with dlopen the first time a model is used (src/gg/models/load_model_plugin.h), so that
#   commands without a model do not pay LibTorch's ~0.5 s of start-up. Built next to the executables.
set(GG_HAVE_TORCH OFF)
if(NOT GG_WITH_TORCH STREQUAL "OFF")
  if(GG_WITH_TORCH STREQUAL "ON")
    find_package(Torch REQUIRED)
  else()
    find_package(Torch QUIET)
  endif()
  if(Torch_FOUND OR TORCH_FOUND)
    set(GG_HAVE_TORCH ON)
  endif()
endif()
if(GG_HAVE_TORCH)
  message(STATUS "garmentgen: LibTorch ${Torch_VERSION} found, building gg_models and its plug-in")
  set(GG_TORCH_PLUGIN_NAME garmentgen-torch)
  # gg_module's glob is recursive; the plug-in's sources (torch/) are not part of gg_models.
  file(GLOB gg_models_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/gg/models/*.cpp)
  add_library(gg_models STATIC ${gg_models_srcs})
  target_include_directories(gg_models PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(gg_models PUBLIC gg_deform gg_render gg_io PRIVATE ${CMAKE_DL_LIBS} gg_warnings)
  target_compile_definitions(gg_models PUBLIC GG_MODEL_PLUGIN_FILE="${GG_TORCH_PLUGIN_NAME}.so")

  file(GLOB gg_torch_plugin_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/gg/models/torch/*.cpp)
  add_library(gg_torch_plugin MODULE ${gg_torch_plugin_srcs})
  # Header-only use of garmentgen (errors, RenderImage, the interface): no module is linked in.
  target_include_directories(gg_torch_plugin PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(gg_torch_plugin PRIVATE torch Eigen3::Eigen fmt::fmt gg_warnings)
  target_compile_definitions(gg_torch_plugin PRIVATE GG_TORCH_VERSION="${Torch_VERSION}"
                             GG_VERSION="${PROJECT_VERSION}")
  target_link_options(gg_torch_plugin PRIVATE -Wl,--no-undefined)
  set_target_properties(gg_torch_plugin PROPERTIES PREFIX "" OUTPUT_NAME ${GG_TORCH_PLUGIN_NAME}
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
else()
  message(STATUS "garmentgen: building without LibTorch (no --embed-model, --clip-model, --lpips-model)")
endif()
