# env: every environment behind one interface and a registry. Links only ssc::base and
# OpenCV (conditioning resize, viewer output) - never DDS or nn.
add_library(ssc_env
  env.cc
  builtin_envs.cc
  experts.cc
  alchemy/alchemy.cc
  location2d/location2d.cc
  trivial/trivial.cc
)
add_library(ssc::env ALIAS ssc_env)
target_include_directories(ssc_env PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_env
  PUBLIC ssc::base
  PRIVATE opencv_core opencv_imgproc ssc_warnings ssc_arch)
add_subdirectory(tools)
