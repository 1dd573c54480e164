# Pictures of a run's final state: rasterizer, PNG encoder, run-file reader, and
# `fragsim picture` on the command line (bad input named, one line on stderr); at the end,
# interval snapshots from `fragsim run` (their library tests are in test_series_snapshot.cpp).
if(TARGET fragkit_sim)
  find_package(ZLIB REQUIRED)  # the test's PNG decoder
  fragkit_add_catch_test(test_sim_render
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_render.cpp
            ${CMAKE_CURRENT_LIST_DIR}/test_render_damage.cpp
    LIBS fragkit::sim fragkit::core ZLIB::ZLIB)
endif()
if(TARGET fragsim)
  add_test(NAME "fragsim picture: a missing run file is named"
    COMMAND fragsim picture ${PROJECT_BINARY_DIR}/test-tmp/render/no_such_run.h5)
  set_tests_properties("fragsim picture: a missing run file is named" PROPERTIES
    PASS_REGULAR_EXPRESSION "no_such_run.h5' \\(run file\\): file does not exist")
  add_test(NAME "fragsim picture: a bad --view is named"
    COMMAND fragsim picture x.h5 --view front)
  set_tests_properties("fragsim picture: a bad --view is named" PROPERTIES
    PASS_REGULAR_EXPRESSION "^fragsim picture --view: front not in \\{side,top,both,cut,side\\+cut\\}")
  add_test(NAME "fragsim picture: a bad --colour is named"
    COMMAND fragsim picture x.h5 --colour red)
  set_tests_properties("fragsim picture: a bad --colour is named" PROPERTIES
    PASS_REGULAR_EXPRESSION "^fragsim picture --colour: red not in \\{fragment,damage\\}")
  add_test(NAME "fragsim picture: a bad --slab is named"
    COMMAND fragsim picture x.h5 --slab -1e-4)
  set_tests_properties("fragsim picture: a bad --slab is named" PROPERTIES
    PASS_REGULAR_EXPRESSION "^fragsim picture --slab: a thickness >= 0 m, not -1e-4")
  add_test(NAME "fragsim picture: a bad --width is named"
    COMMAND fragsim picture x.h5 --width 0)
  set_tests_properties("fragsim picture: a bad --width is named" PROPERTIES
    PASS_REGULAR_EXPRESSION "^fragsim picture --width: an image width in \\[64, 20000\\] px, not 0")
  add_test(NAME "fragsim picture: exits non-zero on bad input"
    COMMAND fragsim picture ${PROJECT_BINARY_DIR}/test-tmp/render/no_such_run.h5)
  set_tests_properties("fragsim picture: exits non-zero on bad input" PROPERTIES WILL_FAIL TRUE)
endif()
if(TARGET fragsim)
  # end to end: a tiny run, then its picture (both views) with the caption from the run file
  set(_pic ${PROJECT_BINARY_DIR}/test-tmp/render)
  add_test(NAME "fragsim picture: the picture of a tiny run, caption from the run file"
    COMMAND sh -c "mkdir -p '${_pic}' && '$<TARGET_FILE:fragsim>' run --set sample.target_particles=60 \
--set integration.max_time=5e-6 --set output.progress=false --set integration.threads=1 --out '${_pic}/tiny_run.h5' > /dev/null && \
'$<TARGET_FILE:fragsim>' picture '${_pic}/tiny_run.h5' --view both --width 300 && test -s '${_pic}/tiny_run.png'")
  set_tests_properties("fragsim picture: the picture of a tiny run, caption from the run file" PROPERTIES
    PASS_REGULAR_EXPRESSION "wrote .*tiny_run.png \\(300 x [0-9]+ px\\): default   v0 = 75 m/s   [0-9]+ fragments   M_max/M0 = [01]\\.[0-9]+"
    TIMEOUT 60)
  add_test(NAME "fragsim picture: damage colours and the cut of a tiny run"
    COMMAND sh -c "mkdir -p '${_pic}' && '$<TARGET_FILE:fragsim>' run --set sample.target_particles=60 \
--set integration.max_time=5e-6 --set output.progress=false --set integration.threads=1 --out '${_pic}/tiny_damage.h5' > /dev/null && \
'$<TARGET_FILE:fragsim>' picture '${_pic}/tiny_damage.h5' --colour damage --view side+cut --width 400 && test -s '${_pic}/tiny_damage.png'")
  set_tests_properties("fragsim picture: damage colours and the cut of a tiny run" PROPERTIES
    PASS_REGULAR_EXPRESSION "wrote .*tiny_damage.png \\(400 x [0-9]+ px\\): default   v0 = 75 m/s   [0-9]+ fragments   M_max/M0 = [01]\\.[0-9]+   broken [0-9]+ of [0-9]+ beams"
    TIMEOUT 60)
endif()

# Interval snapshots: `fragsim run` with output.snapshots writes them into the run
# file and the XDMF series beside it; with checkpoints they are refused in one line.
if(TARGET fragsim)
  set(_snap ${PROJECT_BINARY_DIR}/test-tmp/snapshots)
  set(_tiny_run --set sample.target_particles=60 --set integration.max_time=5e-6 --set output.progress=false
                --set integration.threads=1 --set output.snapshots=true --set output.snapshot_interval=1e-6)
  string(REPLACE ";" " " _tiny_args "${_tiny_run}")
  add_test(NAME "fragsim run: output.snapshots writes /snapshots and RUN_snapshots.xdmf"
    COMMAND sh -c "rm -rf '${_snap}' && mkdir -p '${_snap}' && '$<TARGET_FILE:fragsim>' run ${_tiny_args} \
--out '${_snap}/snap_run.h5' && test -s '${_snap}/snap_run_snapshots.xdmf' && grep -q 'snap_run.h5:/snapshots/0005/position' '${_snap}/snap_run_snapshots.xdmf'")
  set_tests_properties("fragsim run: output.snapshots writes /snapshots and RUN_snapshots.xdmf" PROPERTIES
    PASS_REGULAR_EXPRESSION "snapshots +[0-9]+ in /snapshots \\(ParaView: snap_run_snapshots.xdmf\\)" TIMEOUT 60
    FIXTURES_SETUP snapshot_run)
  add_test(NAME "fragsim run: output.snapshots with --checkpoint is refused naming both"
    COMMAND sh -c "mkdir -p '${_snap}-refused' && cd '${_snap}-refused' && rm -f refused.h5 && \
if '$<TARGET_FILE:fragsim>' run ${_tiny_args} --checkpoint ck.h5 --checkpoint-every 1e-6 --out refused.h5 2> refused.err; \
then exit 1; fi; test $(wc -l < refused.err) -eq 1 && test ! -e refused.h5 && test ! -e ck.h5 && cat refused.err")
  set_tests_properties("fragsim run: output.snapshots with --checkpoint is refused naming both" PROPERTIES
    PASS_REGULAR_EXPRESSION "Scene::output.snapshots = true. Violated constraint: false with --checkpoint or --restart")
endif()
if(TARGET fragsim)
  add_test(NAME "fragsim picture --snapshot: draws snapshot 2 of the snapshot run, refuses one past the last"
    COMMAND sh -c "'$<TARGET_FILE:fragsim>' picture '${_snap}/snap_run.h5' --snapshot 2 --width 200 && \
if '$<TARGET_FILE:fragsim>' picture '${_snap}/snap_run.h5' --snapshot 99 --width 200; then exit 1; fi")
  set_tests_properties("fragsim picture --snapshot: draws snapshot 2 of the snapshot run, refuses one past the last"
    PROPERTIES FIXTURES_REQUIRED snapshot_run
    PASS_REGULAR_EXPRESSION "snap_run.png \\(200 x [0-9]+ px\\): default   v0 = 75 m/s   t = [0-9.]+ us.*fragsim::--snapshot = 99. Violated constraint: in \\[0, [0-9]+\\]")
endif()

# Morphology of a final state (Timar et al., PRL 104, 095502 (2010), Fig. 1): flattening, contact zone, meridional cracks.
if(TARGET fragkit_sim)
  fragkit_add_catch_test(test_sim_morphology
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_morphology.cpp
    LIBS fragkit::sim fragkit::core)
endif()
if(TARGET fragsim)
  # `fragsim info` prints the morphology of a run and writes its CSV line; a packing file has none
  set(_morph ${PROJECT_BINARY_DIR}/test-tmp/morphology-cli)
  add_test(NAME "fragsim info: morphology lines and --morphology-csv of a tiny run"
    COMMAND sh -c "rm -rf '${_morph}' && mkdir -p '${_morph}' && '$<TARGET_FILE:fragsim>' run --set sample.target_particles=60 \
--set integration.max_time=5e-6 --set output.progress=false --set integration.threads=1 --out '${_morph}/run.h5' > /dev/null && \
'$<TARGET_FILE:fragsim>' info '${_morph}/run.h5' '${_morph}/run.h5' --morphology-csv '${_morph}/m.csv' && \
test $(wc -l < '${_morph}/m.csv') -eq 3 && head -1 '${_morph}/m.csv' | grep -q '^run_file,scene,impact_velocity_m_s,'")
  set_tests_properties("fragsim info: morphology lines and --morphology-csv of a tiny run" PROPERTIES
    PASS_REGULAR_EXPRESSION "morphology    largest fragment \\([0-9]+ particles\\): flattening 1 - h/D = .*contact zone.*wrote .*m.csv \\(2 runs\\)"
    TIMEOUT 60)
  add_test(NAME "fragsim info --morphology-csv: a packing file is refused naming it"
    COMMAND sh -c "mkdir -p '${_morph}-pack' && '$<TARGET_FILE:fragsim>' pack --set sample.target_particles=60 \
--set integration.threads=1 --out '${_morph}-pack/p.h5' > /dev/null && \
if '$<TARGET_FILE:fragsim>' info '${_morph}-pack/p.h5' --morphology-csv '${_morph}-pack/m.csv'; then exit 1; fi; test ! -e '${_morph}-pack/m.csv'")
  set_tests_properties("fragsim info --morphology-csv: a packing file is refused naming it" PROPERTIES
    PASS_REGULAR_EXPRESSION "p.h5.*a packing file, not a run file \\(--morphology-csv needs run files\\)" TIMEOUT 60)
endif()
if(TARGET fragsim)
  add_test(NAME "fragsim picture: a bad --frame-mass is named"
    COMMAND fragsim picture x.h5 --frame-mass 1.5)
  set_tests_properties("fragsim picture: a bad --frame-mass is named" PROPERTIES
    PASS_REGULAR_EXPRESSION "^fragsim picture --frame-mass: a mass fraction in \\(0, 1\\], not 1.5")
endif()

# ParaView check: a real XDMF reader (ParaView's python3-paraview, or VTK built with its
# Xdmf modules) opens the snapshot series and the final-state file of a tiny run and must give
# the run file's points, arrays and time steps; SKIPPED (exit 77) when no reader or no h5py is
# installed (CI installs neither), never passed silently.
if(TARGET fragsim)
  find_program(FRAGKIT_XDMF_CHECK_PYTHON python3 HINTS /usr/bin NO_DEFAULT_PATH)
  find_program(FRAGKIT_XDMF_CHECK_PYTHON python3)
  set(_xc ${PROJECT_BINARY_DIR}/test-tmp/xdmf-check)
  if(FRAGKIT_XDMF_CHECK_PYTHON)
    set(_xc_py "'${FRAGKIT_XDMF_CHECK_PYTHON}' '${CMAKE_CURRENT_LIST_DIR}/xdmf_vtk_check.py' '${_xc}/run.h5' '${_xc}/run_snapshots.xdmf' '${_xc}/final.xdmf'")
  else()
    set(_xc_py "echo 'xdmf check SKIPPED: no python3'; exit 77")
  endif()
  add_test(NAME "fragsim XDMF: a real reader (ParaView/VTK) gives the run file's points, arrays and time steps"
    COMMAND sh -c "rm -rf '${_xc}' && mkdir -p '${_xc}' && '$<TARGET_FILE:fragsim>' run --set sample.target_particles=60 \
--set integration.max_time=5e-6 --set output.progress=false --set integration.threads=1 --set output.snapshots=true \
--set output.snapshot_interval=1e-6 --out '${_xc}/run.h5' --xdmf '${_xc}/final.xdmf' > /dev/null && ${_xc_py}")
  set_tests_properties("fragsim XDMF: a real reader (ParaView/VTK) gives the run file's points, arrays and time steps"
    PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 ENVIRONMENT "OMP_WAIT_POLICY=passive")
endif()
