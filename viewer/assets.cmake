# The viewer's assets, compiled into lode_engine (included from the top CMakeLists.txt after
# lode_engine is defined): viewer/page.html and viewer/view.js always; three.js and OrbitControls
# from viewer/node_modules (npm ci, pinned by package-lock.json) when it is there. Without it Lode
# still builds, view_available() is false and `lode view` says how to get the viewer.
# The generated view_assets.cpp pulls the files in with .incbin and names their SHA-256, so a
# changed asset changes the source (ccache and Ninja both see it).
set(LODE_VIEWER_DIR ${PROJECT_SOURCE_DIR}/viewer)
set(LODE_VIEWER_THREE_DIR ${LODE_VIEWER_DIR}/node_modules/three CACHE PATH
    "three.js package to build into lode view (a missing folder builds lode without its viewer)")
set(LODE_THREE_DIR ${LODE_VIEWER_THREE_DIR})
# Configure again by itself when `npm ci` adds (or removes) three.js after a configure.
file(GLOB _lode_three_present CONFIGURE_DEPENDS ${LODE_THREE_DIR}/package.json)
set(LODE_VIEW_ASSET_FILES ${LODE_VIEWER_DIR}/page.html ${LODE_VIEWER_DIR}/view.js)
if(EXISTS ${LODE_THREE_DIR}/build/three.core.min.js AND EXISTS ${LODE_THREE_DIR}/build/three.module.min.js
   AND EXISTS ${LODE_THREE_DIR}/examples/jsm/controls/OrbitControls.js)
  set(LODE_VIEW_WITH_THREE ON)
  list(APPEND LODE_VIEW_ASSET_FILES ${LODE_THREE_DIR}/build/three.core.min.js ${LODE_THREE_DIR}/build/three.module.min.js
       ${LODE_THREE_DIR}/examples/jsm/controls/OrbitControls.js ${LODE_THREE_DIR}/package.json)
  message(STATUS "lode view: three.js from ${LODE_THREE_DIR}")
else()
  set(LODE_VIEW_WITH_THREE OFF)
  message(STATUS "lode view: viewer/node_modules/three not found: `lode view` is built without its viewer "
                 "(run `npm ci` in viewer/, then configure again)")
endif()
set(LODE_VIEW_ASSETS_CPP ${PROJECT_BINARY_DIR}/generated/view_assets.cpp)
add_custom_command(
  OUTPUT ${LODE_VIEW_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DVIEWER_DIR=${LODE_VIEWER_DIR} -DTHREE_DIR=${LODE_THREE_DIR} -DWITH_THREE=${LODE_VIEW_WITH_THREE}
          -DOUT=${LODE_VIEW_ASSETS_CPP} -P ${LODE_VIEWER_DIR}/gen_assets.cmake
  DEPENDS ${LODE_VIEW_ASSET_FILES} ${LODE_VIEWER_DIR}/gen_assets.cmake
  COMMENT "Embedding the viewer assets"
  VERBATIM)
target_sources(lode_engine PRIVATE ${LODE_VIEW_ASSETS_CPP})
# Deflate for the page's buffers: plain -lz, so the exported static library needs no find_dependency.
target_link_libraries(lode_engine PRIVATE z)
