# The studio page: web/studio/studio.js bundled with three.js (npm, web/node_modules, installed by
# `make deps`) by esbuild into build/web/studio/ with index.html and studio.css; `garmentgen serve`
# finds it there (<bin>/../web/studio). Nothing is fetched at run time.
find_program(GG_ESBUILD esbuild HINTS ${PROJECT_SOURCE_DIR}/web/node_modules/.bin NO_DEFAULT_PATH)
set(GG_STUDIO_WEB_DIR ${CMAKE_BINARY_DIR}/web/studio)
if(GG_ESBUILD)
  set(studio_src ${PROJECT_SOURCE_DIR}/web/studio)
  add_custom_command(
    OUTPUT ${GG_STUDIO_WEB_DIR}/studio.bundle.js ${GG_STUDIO_WEB_DIR}/index.html ${GG_STUDIO_WEB_DIR}/studio.css
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GG_STUDIO_WEB_DIR}
    COMMAND ${GG_ESBUILD} ${studio_src}/studio.js --bundle --format=iife --minify --log-level=warning
            --outfile=${GG_STUDIO_WEB_DIR}/studio.bundle.js
    COMMAND ${CMAKE_COMMAND} -E copy ${studio_src}/index.html ${studio_src}/studio.css ${GG_STUDIO_WEB_DIR}/
    DEPENDS ${studio_src}/studio.js ${studio_src}/index.html ${studio_src}/studio.css
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/web
    COMMENT "Bundling the studio page (esbuild, three.js)")
  add_custom_target(studio_web ALL DEPENDS ${GG_STUDIO_WEB_DIR}/studio.bundle.js)
  add_dependencies(garmentgen studio_web)  # serve needs the page beside the binary
else()
  message(WARNING "esbuild not found in web/node_modules (run make deps): the studio page is not built")
endif()
