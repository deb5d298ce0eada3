add_subdirectory(render)

# Debian ships Bullet twice: single precision (libBulletDynamics.so, BulletConfig.cmake) and
# double precision (libBulletDynamics-float64.so, BulletConfig-float64.cmake, which defines
# BT_USE_DOUBLE_PRECISION; pkg-config describes neither define). The room uses the double build;
# headers compiled without the define against it would disagree on btScalar and every struct
# holding one, so the define travels with the libraries in this one target
# (tests/unit/env/room3d_test.cc checks the two agree).
find_path(BULLET_INCLUDE_DIR btBulletDynamicsCommon.h PATH_SUFFIXES bullet REQUIRED)
find_library(BULLET_DYNAMICS_LIBRARY BulletDynamics-float64 REQUIRED)
find_library(BULLET_COLLISION_LIBRARY BulletCollision-float64 REQUIRED)
find_library(BULLET_LINEAR_MATH_LIBRARY LinearMath-float64 REQUIRED)
add_library(ssc_bullet INTERFACE)
target_include_directories(ssc_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIR})
target_compile_definitions(ssc_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
target_link_libraries(ssc_bullet INTERFACE ${BULLET_DYNAMICS_LIBRARY} ${BULLET_COLLISION_LIBRARY}
                      ${BULLET_LINEAR_MATH_LIBRARY})

ssc_add_env(room3d SPEC_SOURCES room3d_spec.cc SOURCES room3d.cc room3d_world.cc
            LIBS ssc_bullet ssc_room3d_render)
