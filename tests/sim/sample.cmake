# Tests of the sample side of fragkit::sim: packer, Delaunay bonds, packing, scene and run files.
if(TARGET fragkit_sim)
  fragkit_add_catch_test(test_sim_sample
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_packer.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_delaunay.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_bond_gaps.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_packing_file.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_scene_file.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_run_file.cpp
    LIBS fragkit::sim fragkit::core)
endif()

# The fragsim program: bad input gives one line on stderr, a non-zero exit and no output file.
if(TARGET fragsim)
  set(_scenes ${PROJECT_SOURCE_DIR}/data-samples/scenes)
  set(_tmp ${PROJECT_BINARY_DIR}/test-tmp)
  add_test(NAME "fragsim: a bad --set fails with the key named and writes nothing"
    COMMAND sh -c "rm -f '${_tmp}/bad_set.h5'; mkdir -p '${_tmp}'; \
if '$<TARGET_FILE:fragsim>' run '${_scenes}/smoke.toml' --set impact.speed=3 --out '${_tmp}/bad_set.h5' 2> '${_tmp}/bad_set.err'; then exit 1; fi; \
test $(wc -l < '${_tmp}/bad_set.err') -eq 1 && grep -q 'unknown key impact.speed; allowed keys in \\[impact\\]: velocity' '${_tmp}/bad_set.err' && test ! -e '${_tmp}/bad_set.h5'")
  add_test(NAME "fragsim: a missing scene file fails naming it"
    COMMAND sh -c "if '$<TARGET_FILE:fragsim>' run '${_scenes}/no_such.toml' 2> '${_tmp}/missing.err'; then exit 1; fi; \
grep -q \"no_such.toml' (scene TOML file): file does not exist\" '${_tmp}/missing.err'")
  add_test(NAME "fragsim: scene --doc lists every section" COMMAND fragsim scene --doc)
  set_tests_properties("fragsim: scene --doc lists every section" PROPERTIES
    PASS_REGULAR_EXPRESSION "output.progress")
  add_test(NAME "fragsim: pack writes the smoke packing with its figures"
    COMMAND fragsim pack ${_scenes}/smoke.toml --out ${_tmp}/smoke_pack.h5)
  set_tests_properties("fragsim: pack writes the smoke packing with its figures" PROPERTIES
    PASS_REGULAR_EXPRESSION "particles +300\nbeams +[0-9]+\ncoordination +1[0-9]\\.")
  add_test(NAME "fragsim: pack with touching bonds reports the gaps and the unbonded edges"
    COMMAND fragsim pack ${_scenes}/smoke.toml --set sample.bonding=touching --out ${_tmp}/smoke_touch.h5)
  set_tests_properties("fragsim: pack with touching bonds reports the gaps and the unbonded edges" PROPERTIES
    PASS_REGULAR_EXPRESSION "bonding +touching, gap l0/\\(r_i \\+ r_j\\) - 1 < 0.005\nbond gaps +l0/\\(r_i \\+ r_j\\) - 1 of [0-9]+ beams: min [0-9.e-]+, 5% .*max 0\\.00[0-4][0-9]*\nbeam count +[3-7]\\.[0-9]+ beams per particle .*\nunbonded +[0-9]+ Delaunay edges")
  add_test(NAME "fragsim (slow): run the smoke scene, then info reads the run file"
    COMMAND sh -c "'$<TARGET_FILE:fragsim>' run '${_scenes}/smoke.toml' --out '${_tmp}/smoke_run.h5' > /dev/null && \
'$<TARGET_FILE:fragsim>' info '${_tmp}/smoke_run.h5'")
  set_tests_properties("fragsim (slow): run the smoke scene, then info reads the run file" PROPERTIES
    LABELS slow PASS_REGULAR_EXPRESSION "fragments +[0-9]+ +sphere mass m0")
endif()

# A bad output path (a folder for a file, a path under a file, /sys) is refused before any
# work, naming the subcommand, the option and the path; nothing is packed, run or written.
# So is a sample of 1e8 particles (about 200 GB) on a machine with less memory.
if(TARGET fragsim)
  add_test(NAME "fragsim run, pack, info, picture: bad output paths refused before the work"
    COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/output_paths_cli.sh $<TARGET_FILE:fragsim> ${PROJECT_BINARY_DIR}/test-tmp sim)
  set_tests_properties("fragsim run, pack, info, picture: bad output paths refused before the work"
    PROPERTIES PASS_REGULAR_EXPRESSION "output paths CLI \\(sim\\): ok" TIMEOUT 60)
endif()
