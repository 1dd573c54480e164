# Packer and Delaunay benchmark (sim sample): bench_packer. Include from tests/bench/CMakeLists.txt.
if(TARGET fragkit_sim)
  add_executable(bench_packer ${CMAKE_CURRENT_LIST_DIR}/bench_packer.cpp)
  target_link_libraries(bench_packer PRIVATE fragkit::sim benchmark::benchmark)
endif()
