# The web code, one npm set-up and one esbuild step. package.json at the repository root (three.js,
# esbuild, and the test tools gltf-validator and playwright-core) is installed into node_modules/
# by `make deps` (npm ci). One esbuild run bundles both entry points with three.js:
#   web/viewer/index.js  -> ${GG_WEB_BUNDLE} = build/web/viewer.bundle.js (window.GarmentViewer,
#                           embedded in report.html)
#   web/studio/studio.js -> build/web/studio/studio.bundle.js, beside index.html and studio.css:
#                           the page `garmentgen serve` ships (<bin>/../web/studio)
# Nothing is fetched at run time. Without node_modules both are left out and configure says so.
set(GG_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
set(GG_NODE_MODULES ${PROJECT_SOURCE_DIR}/node_modules)
set(GG_WEB_BUNDLE ${CMAKE_BINARY_DIR}/web/viewer.bundle.js)
set(GG_STUDIO_WEB_DIR ${CMAKE_BINARY_DIR}/web/studio)
set(GG_ESBUILD ${GG_NODE_MODULES}/.bin/esbuild)
if(EXISTS ${GG_ESBUILD} AND EXISTS ${GG_NODE_MODULES}/three/package.json)
  set(GG_HAVE_WEB_VIEWER ON)
  file(GLOB gg_web_sources CONFIGURE_DEPENDS ${GG_WEB_DIR}/viewer/*.js ${GG_WEB_DIR}/studio/*.js)
  add_custom_command(
    OUTPUT ${GG_WEB_BUNDLE} ${GG_STUDIO_WEB_DIR}/studio.bundle.js ${GG_STUDIO_WEB_DIR}/index.html
           ${GG_STUDIO_WEB_DIR}/studio.css
    COMMAND ${GG_ESBUILD} viewer.bundle=web/viewer/index.js studio/studio.bundle=web/studio/studio.js
            --bundle --format=iife --minify --target=es2019 --legal-comments=eof --log-level=warning
            --outdir=${CMAKE_BINARY_DIR}/web
    COMMAND ${CMAKE_COMMAND} -E copy web/studio/index.html web/studio/studio.css ${GG_STUDIO_WEB_DIR}/
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DEPENDS ${gg_web_sources} ${GG_WEB_DIR}/studio/index.html ${GG_WEB_DIR}/studio/studio.css
            ${PROJECT_SOURCE_DIR}/package-lock.json
    COMMENT "Bundling the web viewer and the studio page (esbuild, three.js)"
    VERBATIM)
  add_custom_target(gg_web ALL DEPENDS ${GG_WEB_BUNDLE} ${GG_STUDIO_WEB_DIR}/studio.bundle.js)
else()
  set(GG_HAVE_WEB_VIEWER OFF)
  message(WARNING "node_modules is missing (run `make deps`): the three.js viewer and the studio page are "
                  "not built (report.html has no interactive 3D view, `garmentgen serve` no page)")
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
