# Sanitized builds run several times slower: the time limits of the script tests scale.
if(HABANERO_SANITIZE)
  set(HABANERO_TIMEOUT_FACTOR 8)
else()
  set(HABANERO_TIMEOUT_FACTOR 1)
endif()
math(EXPR T300 "300 * ${HABANERO_TIMEOUT_FACTOR}")
math(EXPR T600 "600 * ${HABANERO_TIMEOUT_FACTOR}")
math(EXPR T900 "900 * ${HABANERO_TIMEOUT_FACTOR}")

# One executable per module; every test is registered with CTest through gtest_discover_tests.
function(habanero_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gmock GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
  # The physics and ZIP plug-ins, which habanero_app loads on demand (apps/physics_plugin.h).
  add_dependencies(${name} habanero_physics habanero_zip)
endfunction()

habanero_test(test_core SOURCES core/test_model.cpp core/test_random.cpp core/test_allocator.cpp
              LIBS habanero_core LABELS core)
habanero_test(test_epuck SOURCES epuck/test_motion.cpp epuck/test_sensors.cpp
              epuck/test_determinism.cpp epuck/test_models.cpp
              epuck/test_calibrated_motion.cpp
              LIBS habanero_sim habanero_calibration LABELS epuck)
habanero_test(test_world SOURCES world/test_arena.cpp world/test_argos_start.cpp LIBS habanero_sim LABELS world)
target_compile_definitions(test_world PRIVATE HABANERO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
habanero_test(test_behaviours SOURCES automode/test_behaviours.cpp automode/test_trail_fade.cpp
              LIBS habanero_app
              LABELS automode)
habanero_test(test_cli SOURCES apps/test_cli.cpp LIBS habanero_physics_app ZLIB::ZLIB LABELS cli)
target_compile_definitions(test_cli PRIVATE HABANERO_BINARY="$<TARGET_FILE:habanero>")
add_dependencies(test_cli habanero)
habanero_test(test_design_resume SOURCES apps/test_design_resume.cpp LIBS habanero_app LABELS cli)
target_compile_definitions(test_design_resume PRIVATE HABANERO_BINARY="$<TARGET_FILE:habanero>")
add_dependencies(test_design_resume habanero)
habanero_test(test_app SOURCES apps/test_threads.cpp apps/test_plugin.cpp LIBS habanero_app LABELS cli)
target_compile_definitions(test_app PRIVATE HABANERO_ZIP_PLUGIN_FILE="$<TARGET_FILE:habanero_zip>")
habanero_test(test_hardening SOURCES apps/test_hardening.cpp LIBS habanero_app LABELS cli)
target_compile_definitions(test_hardening PRIVATE HABANERO_BINARY="$<TARGET_FILE:habanero>")
add_dependencies(test_hardening habanero habanero-calibrate)
habanero_test(test_recording SOURCES apps/test_recording.cpp LIBS habanero_app LABELS cli)
target_compile_definitions(test_recording PRIVATE HABANERO_BINARY="$<TARGET_FILE:habanero>")
add_dependencies(test_recording habanero)
habanero_test(test_realities SOURCES apps/test_realities.cpp LIBS habanero_app LABELS cli)
target_compile_definitions(test_realities PRIVATE HABANERO_BINARY="$<TARGET_FILE:habanero>")
add_dependencies(test_realities habanero)
habanero_test(test_score SOURCES apps/test_score.cpp LIBS habanero_app LABELS cli)
target_compile_definitions(test_score PRIVATE HABANERO_BINARY="$<TARGET_FILE:habanero>")
add_dependencies(test_score habanero)
habanero_test(test_report SOURCES apps/test_report.cpp LIBS habanero_app LABELS cli)
target_compile_definitions(test_report PRIVATE HABANERO_BINARY="$<TARGET_FILE:habanero>")
add_dependencies(test_report habanero)
habanero_test(test_noise_injection SOURCES apps/test_noise_injection.cpp LIBS habanero_app LABELS cli)
target_compile_definitions(test_noise_injection PRIVATE HABANERO_BINARY="$<TARGET_FILE:habanero>")
add_dependencies(test_noise_injection habanero)
habanero_test(test_gap SOURCES apps/test_gap.cpp LIBS habanero_app LABELS cli)
target_compile_definitions(test_gap PRIVATE HABANERO_BINARY="$<TARGET_FILE:habanero>")
add_dependencies(test_gap habanero)
habanero_test(test_study SOURCES study/test_perturbation.cpp study/test_statistics.cpp
              study/test_plots.cpp LIBS habanero_study tinyxml2::tinyxml2 LABELS study)
add_subdirectory(photochromic)
habanero_test(test_automode SOURCES automode/test_mission.cpp automode/test_fsm_string.cpp
              automode/test_lazy_camera.cpp automode/test_health.cpp
              automode/test_abstract_sim.cpp LIBS habanero_app LABELS automode)
habanero_test(test_race SOURCES automode/test_race_stats.cpp automode/test_param_space.cpp
              automode/test_race_iterated.cpp automode/test_evopheromone.cpp
              automode/test_modules.cpp
              LIBS habanero_design LABELS automode)
habanero_test(test_uv SOURCES optics/test_uv.cpp LIBS habanero_optics LABELS optics)
habanero_test(test_camera SOURCES optics/test_camera.cpp LIBS habanero_optics LABELS optics)
# Real irace against the target runner (slow: about 2 minutes on 2 cores).
add_test(NAME Irace.StockIraceRunsTheTargetRunnerToCompletion
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/irace_test.sh $<TARGET_FILE:habanero>)
set_tests_properties(Irace.StockIraceRunsTheTargetRunnerToCompletion PROPERTIES
                     LABELS "irace;slow" TIMEOUT ${T900})
add_test(NAME Mpi.ThreeRanksDesignLikeOneThread
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/mpi_test.sh $<TARGET_FILE:habanero>)
set_tests_properties(Mpi.ThreeRanksDesignLikeOneThread PROPERTIES LABELS "mpi" TIMEOUT ${T600})
# The program starts without ODE, OpenCV and libzip; the plug-ins bring them when a run needs them.
add_test(NAME HabaneroStart.NoPhysicsLibrariesAtStart
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/start_libraries_test.sh $<TARGET_FILE:habanero>)
set_tests_properties(HabaneroStart.NoPhysicsLibrariesAtStart PROPERTIES TIMEOUT ${T300} LABELS cli)
# The abstract profile against the ARGoS3 reference tables, on a subset (docs/argos.md).
add_test(NAME ArgosReference.AbstractProfileAgreesOnASubset
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/argos_reference_test.sh $<TARGET_FILE:habanero>)
set_tests_properties(ArgosReference.AbstractProfileAgreesOnASubset PROPERTIES
  ENVIRONMENT "ARGOS_LABELS=stop scenario-rendezvous scenario-stop goto-blue avoid-pheromone-thick cond-white cond-pheromone-front"
  TIMEOUT ${T300} LABELS cli)
# The second set of ARGoS3 seeds (docs/argos.md, "Another 20 seeds"), on two controllers.
add_test(NAME ArgosReference.SecondSeedsStartPosesAndTheLag
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/argos_seeds_test.sh $<TARGET_FILE:habanero>)
set_tests_properties(ArgosReference.SecondSeedsStartPosesAndTheLag PROPERTIES
  TIMEOUT ${T300} LABELS cli)
add_test(NAME Campaign.ScriptDesignsAssessesAndKeepsFinishedDesigns
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/campaign_test.sh $<TARGET_FILE:habanero>)
set_tests_properties(Campaign.ScriptDesignsAssessesAndKeepsFinishedDesigns PROPERTIES
                     LABELS "campaign" TIMEOUT ${T600})
add_test(NAME Study.ScriptDesignsAssessesAndReports
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/study_test.sh $<TARGET_FILE:habanero>)
set_tests_properties(Study.ScriptDesignsAssessesAndReports PROPERTIES
                     LABELS "campaign" TIMEOUT ${T600})
# The library front end through its public header (links only Habanero::habanero).
add_executable(test_api api/test_api.cpp)
target_link_libraries(test_api PRIVATE Habanero::habanero GTest::gmock GTest::gtest_main)
gtest_discover_tests(test_api DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "api")
# The installed package: cmake --install, find_package(Habanero) from examples/embed, run it.
# (Not in sanitized builds: the example is built without the sanitizer runtime.)
if(NOT HABANERO_SANITIZE)
  add_test(NAME Api.InstalledPackageBuildsAndRunsTheExample
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/api/install_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(Api.InstalledPackageBuildsAndRunsTheExample PROPERTIES
                       LABELS "api" TIMEOUT ${T300})
endif()
if(HABANERO_BUILD_PYTHON)
  # The Python binding's tests (pytest), with the module of this build.
  add_test(NAME Python.BindingTests
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.BindingTests PROPERTIES LABELS "api;python" TIMEOUT ${T300}
    ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:habanero_python>;HABANERO_CLI=$<TARGET_FILE:habanero>")
endif()
# Every citation in code, model files and docs resolves inside the repository.
if(DEFINED Python3_EXECUTABLE)
  set(HABANERO_TEST_PYTHON ${Python3_EXECUTABLE})
else()
  set(HABANERO_TEST_PYTHON python3)
endif()
add_test(NAME Docs.CitationsResolveInTheRepository
         COMMAND ${HABANERO_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_citations.py
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(Docs.CitationsResolveInTheRepository PROPERTIES LABELS "docs" TIMEOUT 60)
# habanero serve: its HTTP API in process, and the page driven by headless Chromium (skipped,
# exit 77, where no Chromium is installed; .ci/run installs it). Screenshots are kept in
# test-artifacts/viewer of the build folder.
habanero_test(test_serve SOURCES apps/test_serve.cpp LIBS habanero_serve PkgConfig::HTTPLIB
              LABELS "cli;serve")
target_compile_definitions(test_serve PRIVATE HABANERO_BINARY="$<TARGET_FILE:habanero>")
add_test(NAME Viewer.BrowserEditsRunsAndReplays
         COMMAND ${HABANERO_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/browser/test_viewer.py
                 --habanero $<TARGET_FILE:habanero>
                 --artifacts ${PROJECT_BINARY_DIR}/test-artifacts/viewer)
set_tests_properties(Viewer.BrowserEditsRunsAndReplays PROPERTIES LABELS "serve;browser"
                     TIMEOUT ${T300} SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
add_subdirectory(calibration)
# The seeded mutation fuzzer (docs/fuzzing.md): a brief run of each target with a fixed seed.
add_executable(habanero-fuzz fuzz/fuzz.cpp)
target_link_libraries(habanero-fuzz PRIVATE habanero_app habanero_calibration)
target_include_directories(habanero-fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(habanero-fuzz PRIVATE HABANERO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
foreach(target_iterations fsm:200000 model:10000 csv:50000)
  string(REPLACE ":" ";" pair ${target_iterations})
  list(GET pair 0 fuzz_target)
  list(GET pair 1 fuzz_iterations)
  add_test(NAME Fuzz.${fuzz_target}
           COMMAND habanero-fuzz ${fuzz_target} --iterations ${fuzz_iterations} --seed 1
                   --out ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(Fuzz.${fuzz_target} PROPERTIES LABELS fuzz TIMEOUT ${T600})
endforeach()
