# Tutorial tests: run the executables and check their numbers against
# formulas (scripts use /usr/bin/python3 with numpy and h5py).
# Labels (README, "Tests"): physics for a check against closed forms or
# published values, unit for a check of behaviour (files, errors, faults, the
# viewer), mpi for a test on 2 ranks (PROCESSORS 2), slow above about 20 s;
# set at the end of this file.
function(reef_pytest name script)
  add_test(NAME ${name} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${ARGN})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${REEF_TEST_ENV}" TIMEOUT 600)
endfunction()

foreach(c linear_wall linear_particle hertz_wall hertz_particle oblique_sliding oblique_sticking moving_wall)
  reef_pytest(ex2_${c} check_ex2.py $<TARGET_FILE:ex2> ${c})
endforeach()
# Faces and flat sides in gross-sliding oblique impacts (docs/contact.md "Friction").
foreach(l feng linear hertz)
  reef_pytest(ex2_oblique_faces_${l} check_oblique_faces.py $<TARGET_FILE:ex2> ${l})
endforeach()
# Chung & Ooi (2011) impact benchmarks, one ctest per test of the paper (docs/validation.md).
foreach(c 1 2 3 4 5 6 7 8 options)
  reef_pytest(chung_ooi_${c} check_chung_ooi.py $<TARGET_FILE:ex2> ${c})
endforeach()
foreach(c sphere_particle sphere_wall sphere_sdf)
  reef_pytest(ex1_${c} check_ex1.py $<TARGET_FILE:ex1> ${c})
endforeach()
reef_pytest(ex3_ranks_output_restart check_parallel.py $<TARGET_FILE:ex3> ${PROJECT_SOURCE_DIR}/share/options/ex3.opts)
set_tests_properties(ex3_ranks_output_restart PROPERTIES PROCESSORS 2)
reef_pytest(ex3_ls_damped_ranks_restart check_damped_ranks.py $<TARGET_FILE:ex3>)
set_tests_properties(ex3_ls_damped_ranks_restart PROPERTIES PROCESSORS 2)
foreach(v epsd epsd_spheres)
  reef_pytest(ex3_${v}_ranks_restart check_damped_ranks.py $<TARGET_FILE:ex3> ${v})
  set_tests_properties(ex3_${v}_ranks_restart PROPERTIES PROCESSORS 2)
endforeach()
reef_pytest(ex3_narrow_coherence_exact check_coherence.py $<TARGET_FILE:ex3>)
set_tests_properties(ex3_narrow_coherence_exact PROPERTIES PROCESSORS 2)
reef_pytest(ex3_domain_balance check_balance.py $<TARGET_FILE:ex3>)
set_tests_properties(ex3_domain_balance PROPERTIES PROCESSORS 2)
reef_pytest(drivers_objects check_drivers.py $<TARGET_FILE_DIR:ex1>)
reef_pytest(bad_input check_errors.py $<TARGET_FILE_DIR:ex1>)
reef_pytest(bad_input_setup check_bad_input.py $<TARGET_FILE_DIR:ex1>)
reef_pytest(faults_signals_restart check_faults.py $<TARGET_FILE:ex3>)
foreach(c sphere_particle ellipsoid_particle ellipsoid_wall)
  reef_pytest(ex1_ls_${c} check_ex1_ls.py $<TARGET_FILE:ex1> ${c} ${PROJECT_SOURCE_DIR})
endforeach()
foreach(c broadside spin spin_fast spin_violent)
  reef_pytest(ex2_ls_${c} check_ex2_ls.py $<TARGET_FILE:ex2> ${c})
endforeach()
reef_pytest(ex3_wall_removal check_wall_removal.py $<TARGET_FILE:ex3>)
reef_pytest(ex3_viewer_surfaces check_viewer.py $<TARGET_FILE:ex3>)
# Opens the output with ParaView's own reader where ParaView is installed; skipped (77) elsewhere.
reef_pytest(ex3_viewer_paraview check_viewer_paraview.py $<TARGET_FILE:ex3>)
set_tests_properties(ex3_viewer_paraview PROPERTIES SKIP_RETURN_CODE 77)
reef_pytest(sh_from_ls check_sh_from_ls.py $<TARGET_FILE:ex1>)
reef_pytest(ct_to_dem check_ct_to_dem.py $<TARGET_FILE:ex4> $<TARGET_FILE:ex1> ${PROJECT_SOURCE_DIR}/share/options/ex4.opts)
reef_pytest(ex5_tiny_collapse check_collapse.py $<TARGET_FILE:ex5>)
set_tests_properties(ex5_tiny_collapse PROPERTIES PROCESSORS 2)
reef_pytest(ex5_fill_ballistic check_fill_ballistic.py $<TARGET_FILE:ex5>)
reef_pytest(ex5_collapse_sleep check_collapse_sleep.py $<TARGET_FILE:ex5>)
# The paper's Figs. 25-27 (scripts/plot_paper_figures.py, docs/paper-figures.md) from a tiny column of LS ellipsoids.
reef_pytest(ex5_paper_figures check_paper_figures.py $<TARGET_FILE:ex5> ${PROJECT_SOURCE_DIR}/scripts/plot_paper_figures.py)
# The paper's Fig. 19 and Figs. 21-24 (scripts/plot_collapse_views.py, docs/paper-figures.md) from the same column, packing reused with -output_interval.
reef_pytest(ex5_collapse_views check_collapse_views.py $<TARGET_FILE:ex5> ${PROJECT_SOURCE_DIR}/scripts/plot_collapse_views.py)
# The insert generator's oriented-box overlap test against the ellipsoids themselves.
reef_pytest(insert_overlap check_insert_overlap.py $<TARGET_FILE:ex3>)
# The paper's grain populations (scripts/paper-grains: CT lumps and sticks with voids, RF-SH) and their picture (scripts/plot_populations.py).
reef_pytest(paper_grains check_paper_grains.py $<TARGET_FILE_DIR:ex5> ${PROJECT_SOURCE_DIR})
# The demo's collapse (scripts/demo) with grains of a small CT library made by reef-ctgen and reef-ct.
if(TARGET reef-ct AND TARGET reef-ctgen)
  reef_pytest(ex5_library_collapse check_collapse_library.py $<TARGET_FILE_DIR:ex5> ${PROJECT_SOURCE_DIR})
endif()
# scripts/calibrate --fit (docs/calibration.md): a stand-in ex5 with a known response, bad input
# refused before any collapse, and the tiny collapse end to end.
reef_pytest(calibrate_fit_standin check_calibrate_fit.py fake)
reef_pytest(calibrate_fit_standin_two check_calibrate_fit.py fake2)
reef_pytest(calibrate_fit_bad_input check_calibrate_fit.py bad $<TARGET_FILE:ex5>)
reef_pytest(calibrate_fit_tiny_collapse check_calibrate_fit.py ex5 $<TARGET_FILE:ex5>)
reef_pytest(ex3_sleep check_sleep.py $<TARGET_FILE:ex3>)
set_tests_properties(ex3_sleep PROPERTIES PROCESSORS 2)
# Bad files and inputs, faults (docs/validation.md, "Bad input and faults").
reef_pytest(reliability_inputs check_reliability.py $<TARGET_FILE_DIR:ex3> ${PROJECT_SOURCE_DIR}/share/options)
reef_pytest(reliability_collapse check_reliability_ex5.py $<TARGET_FILE:ex5>)
# Mounts a 2 MB tmpfs (root); skipped (77) where it cannot.
reef_pytest(faults_full_disk check_full_disk.py $<TARGET_FILE:ex3>)
set_tests_properties(faults_full_disk PROPERTIES SKIP_RETURN_CODE 77)

# Labels. Every test of this folder has at least one (reef_check_labels).
get_property(_all DIRECTORY PROPERTY TESTS)
set(_physics)
foreach(t IN LISTS _all)
  if(t MATCHES "^(ex1_|ex2_|chung_ooi_)")
    list(APPEND _physics ${t})
  endif()
endforeach()
reef_labels(LABELS physics TESTS ${_physics})
reef_labels(LABELS unit TESTS drivers_objects bad_input bad_input_setup faults_signals_restart ex3_wall_removal ex3_viewer_surfaces
  ex3_viewer_paraview sh_from_ls ct_to_dem ex5_library_collapse reliability_inputs reliability_collapse faults_full_disk
  calibrate_fit_standin calibrate_fit_standin_two calibrate_fit_bad_input calibrate_fit_tiny_collapse ex5_paper_figures
  ex5_collapse_views paper_grains insert_overlap)
foreach(t IN LISTS _all)
  get_property(_p TEST ${t} PROPERTY PROCESSORS)
  if(_p GREATER 1)
    reef_labels(LABELS mpi TESTS ${t})
  endif()
endforeach()
reef_labels(LABELS slow TESTS bad_input_setup ex5_tiny_collapse ex5_fill_ballistic ex5_collapse_sleep ex5_library_collapse ex3_sleep calibrate_fit_tiny_collapse)
reef_check_labels()
