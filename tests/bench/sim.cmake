# Simulation engine benchmark: particle-steps/s and beam updates/s (bench_sim_step).
if(TARGET fragkit_sim)
  add_executable(bench_sim_step ${CMAKE_CURRENT_LIST_DIR}/bench_sim_step.cpp)
  target_link_libraries(bench_sim_step PRIVATE fragkit::sim benchmark::benchmark)
endif()
# Like-for-like peer case (tests/bench/peers): bench_sim_peer XYZR BONDS [steps] [threads]
if(TARGET fragkit_sim)
  add_executable(bench_sim_peer ${CMAKE_CURRENT_LIST_DIR}/bench_sim_peer.cpp)
  target_link_libraries(bench_sim_peer PRIVATE fragkit::sim fragkit::core)
endif()
