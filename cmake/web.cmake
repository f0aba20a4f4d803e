# The web viewer (web/viewer/*.js, three.js from npm) bundled by esbuild into one IIFE file,
# ${GG_WEB_BUNDLE} = build/web/viewer.bundle.js, exposing window.GarmentViewer. `make deps` runs
# `npm ci` in web/; without web/node_modules the bundle (and the 3D view of report.html) is left
# out and configure says so.
set(GG_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
set(GG_WEB_BUNDLE ${CMAKE_BINARY_DIR}/web/viewer.bundle.js)
set(GG_ESBUILD ${GG_WEB_DIR}/node_modules/.bin/esbuild)
if(EXISTS ${GG_ESBUILD} AND EXISTS ${GG_WEB_DIR}/node_modules/three/package.json)
  set(GG_HAVE_WEB_VIEWER ON)
  file(GLOB gg_web_sources CONFIGURE_DEPENDS ${GG_WEB_DIR}/viewer/*.js)
  add_custom_command(
    OUTPUT ${GG_WEB_BUNDLE}
    COMMAND ${GG_ESBUILD} viewer/index.js --bundle --format=iife --minify --target=es2019
            --legal-comments=eof --log-level=warning --outfile=${GG_WEB_BUNDLE}
    WORKING_DIRECTORY ${GG_WEB_DIR}
    DEPENDS ${gg_web_sources} ${GG_WEB_DIR}/package-lock.json
    COMMENT "Bundling the web viewer (three.js) with esbuild"
    VERBATIM)
  add_custom_target(gg_web_viewer ALL DEPENDS ${GG_WEB_BUNDLE})
else()
  set(GG_HAVE_WEB_VIEWER OFF)
  message(WARNING "web/node_modules is missing (run `make deps`): the three.js viewer is not built "
                  "and report.html has no interactive 3D view")
endif()

# gg_embed_file(target symbol file): compiles `file` into `target` as `std::string_view
# gg::symbol()` (declare it where it is used). The file is re-embedded whenever it changes.
function(gg_embed_file target symbol file)
  set(out ${CMAKE_BINARY_DIR}/generated/${symbol}.cpp)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${file} -DOUTPUT=${out} -DSYMBOL=${symbol}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
    DEPENDS ${file} ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
    COMMENT "Embedding ${file}"
    VERBATIM)
  target_sources(${target} PRIVATE ${out})
endfunction()
