# Tests of the sample side of fragkit::sim: packer, Delaunay bonds, packing, scene and run files.
if(TARGET fragkit_sim)
  fragkit_add_catch_test(test_sim_sample
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_packer.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_delaunay.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_packing_file.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_scene_file.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_run_file.cpp
    LIBS fragkit::sim fragkit::table)
endif()
