# ssc_room3d_render: the 3D room's off-screen renderer (OSMesa on llvmpipe, no X server;
# Debian's libosmesa6-dev). Only what steps the room links it: its env library, the render
# tests and the render bench.
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)
find_library(OSMESA_LIBRARY OSMesa REQUIRED)

add_library(ssc_room3d_render STATIC render.cc)
target_include_directories(ssc_room3d_render PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${OSMESA_INCLUDE_DIR})
target_link_libraries(ssc_room3d_render PUBLIC ssc::base PRIVATE ${OSMESA_LIBRARY} ssc_warnings ssc_arch)
add_library(ssc::room3d_render ALIAS ssc_room3d_render)
