# Benchmarks: each prints one JSON line with its figures (run by hand, not by ctest).
foreach(bench transport nn env learning system setter fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${bench}/CMakeLists.txt)
    add_subdirectory(${bench})
  endif()
endforeach()
