# env/tools: the GIF writer (a library over giflib, unit-tested) and the env_view viewer.
add_library(ssc_env_tools gif_writer.cc)
add_library(ssc::env_tools ALIAS ssc_env_tools)
target_include_directories(ssc_env_tools PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_env_tools PUBLIC ssc::base PRIVATE GIF::GIF ssc_warnings ssc_arch)

add_executable(env_view env_view.cc)
target_link_libraries(env_view
  PRIVATE ssc::env ssc::env_tools ssc::base opencv_core opencv_imgproc opencv_imgcodecs ssc_warnings ssc_arch)
