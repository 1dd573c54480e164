# Engine tests (beams, contacts, integrators, energy, healing, fragments): analytic checks
# on hand-built chains, pairs and lattice balls; no packer needed.
if(TARGET fragkit_sim)
  fragkit_add_catch_test(test_sim_engine
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_beam.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_beam_block.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_beam_timoshenko.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_integrator.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_contact.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_contact_block.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_neighbour_list.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_energy.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_healing.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_fragments.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_stop_rule.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_engine_input.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_checkpoint.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_engine_state.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_engine_threads.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_sample_density.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_time_step.cpp
    LIBS fragkit::sim fragkit::core)
endif()

# fragsim run --checkpoint / --restart end to end (restarted run file = uninterrupted one)
# and its bad-option messages.
if(TARGET fragsim)
  add_test(NAME "fragsim: a restarted run equals the uninterrupted run; bad checkpoint options named"
    COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/checkpoint_cli.sh $<TARGET_FILE:fragsim> ${PROJECT_BINARY_DIR}/test-tmp)
  set_tests_properties("fragsim: a restarted run equals the uninterrupted run; bad checkpoint options named"
    PROPERTIES PASS_REGULAR_EXPRESSION "checkpoint CLI: ok" TIMEOUT 60)
endif()
