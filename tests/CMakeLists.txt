include(GoogleTest)

# One executable per test file keeps rebuilds small; ctest discovers every TEST. The folders mirror
# core/'s libraries, and each test links only the library it tests: a test of model/ cannot use
# io/ any more than model/ can.
function(aquapath_test src)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE AQUAPATH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

foreach(src model/test_adaptive.cpp model/test_objective.cpp model/test_parallel.cpp model/test_posterior.cpp)
  aquapath_test(${src} aquapath_model)
endforeach()
foreach(src planners/test_voronoi_path.cpp planners/test_tanbug_path.cpp)
  aquapath_test(${src} aquapath_planners)
endforeach()
foreach(src net/test_channel.cpp net/test_codec.cpp net/test_netsim.cpp)
  aquapath_test(${src} aquapath_net)
endforeach()
foreach(src io/test_scenario.cpp io/test_figures.cpp io/test_ledger_json.cpp)
  aquapath_test(${src} aquapath_io)
endforeach()
foreach(src run/test_runner.cpp run/test_network.cpp run/test_parallel_network.cpp run/test_roles.cpp
    run/test_faults.cpp)
  aquapath_test(${src} aquapath_run aquapath_idl)
endforeach()
aquapath_test(idl/test_wire.cpp aquapath_idl)
# Every IDL struct is explicitly @final (and idlc, where installed, agrees without a warning).
find_program(IDLC idlc)
add_test(NAME idl.extensibility
         COMMAND ${CMAKE_COMMAND} -D IDL=${PROJECT_SOURCE_DIR}/idl/aquapath.idl -D OUT=${CMAKE_CURRENT_BINARY_DIR}/idlc_check
                 -D IDLC=$<$<BOOL:${IDLC}>:${IDLC}> -P ${CMAKE_CURRENT_SOURCE_DIR}/idl/extensibility.cmake)
foreach(src study/test_stats.cpp study/test_sweep.cpp study/test_experiments.cpp)
  aquapath_test(${src} aquapath_study aquapath_idl)  # idl: network mode's frame sizes (wire::cdr_size)
endforeach()

# The layers' #include lines follow core/CMakeLists.txt's table.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -D SRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)

# Every C++ file follows .clang-format.
add_test(NAME format COMMAND ${CMAKE_COMMAND} -D SRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/format.cmake)

# The command line as a user meets it.
foreach(case posterior_json posterior_refused bad_option bad_scenario run_all roles docs_scenario_keys sweep_jobs sweep_bad_vary
        reproduce_bad)
  add_test(NAME cli.${case}
           COMMAND ${CMAKE_COMMAND} -D SIM=$<TARGET_FILE:aquapath-sim> -D SRC=${PROJECT_SOURCE_DIR}
                   -D OUT=${CMAKE_CURRENT_BINARY_DIR}/cli_${case} -D CASE=${case} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.cmake)
endforeach()

# The reproduction page, rendered by headless Chromium (skipped, with a message, without it).
add_test(NAME reproduce.page
         COMMAND ${CMAKE_COMMAND} -D SIM=$<TARGET_FILE:aquapath-sim> -D SRC=${PROJECT_SOURCE_DIR}
                 -D OUT=${CMAKE_CURRENT_BINARY_DIR}/reproduce_page -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/reproduce_page.cmake)
set_tests_properties(reproduce.page PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SKIP: chromium")

if(AQUAPATH_BUILD_PROCESSES)
  # dds/ is built with the processes only (not in the sanitizer build).
  aquapath_test(dds/test_initial_peers.cpp aquapath_dds)
  aquapath_test(dds/test_profiles.cpp aquapath_dds)
  aquapath_test(dds/test_nodelink.cpp aquapath_dds)
  # A listener to discovery, as a DDS tool would be (system.hosts).
  add_executable(aquapath-probe dds/probe.cpp)
  target_link_libraries(aquapath-probe PRIVATE aquapath_dds)
  target_include_directories(aquapath-probe PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # System tests: the real processes through deploy/run.sh (DDS on loopback, each run isolated by
  # its own run name and domain).
  add_executable(aquapath-inject system/inject.cpp)
  target_link_libraries(aquapath-inject PRIVATE aquapath_dds)
  foreach(case equality parallel fault kill restart foreign realtime)
    add_test(NAME system.${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/system/distributed.sh ${case} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
    set_tests_properties(system.${case} PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE)
  endforeach()
  # Several hosts as network namespaces (tests/system/hosts.sh; root only, else skipped).
  foreach(case hosts server tool)
    add_test(NAME system.hosts_${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/system/hosts.sh ${case} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
    set_tests_properties(system.hosts_${case} PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE SKIP_REGULAR_EXPRESSION "SKIP: ip netns")
  endforeach()
  add_executable(aquapath-hang system/hang.cpp)
  target_link_libraries(aquapath-hang PRIVATE aquapath_dds)
  # Signals, exits, collisions and run.sh's options (tests/system/lifecycle.sh).
  foreach(case interrupt standalone watchdog collision secure options)
    add_test(NAME system.${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/system/lifecycle.sh ${case} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
    set_tests_properties(system.${case} PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  endforeach()
  # A node waits out silence while its emulator lives, and leaves when it is gone (tests/system/liveness.sh).
  foreach(case gone server never)
    add_test(NAME system.liveness_${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/system/liveness.sh ${case} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
    set_tests_properties(system.liveness_${case} PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE SKIP_REGULAR_EXPRESSION "SKIP: fast-discovery-server")
  endforeach()
  # Another vendor: Cyclone DDS reads a distributed run (tests/interop).
  add_subdirectory(interop)
endif()

# libFuzzer targets: only in a clang build with -DAQUAPATH_FUZZ=ON (deploy/fuzz.sh).
if(AQUAPATH_FUZZ)
  add_subdirectory(fuzz)
endif()

# cmake --install into a temporary prefix and the Debian package (tests/install/install.sh): in
# the build that CI installs from (with the processes, no sanitizers: the consumer links plainly).
if(AQUAPATH_BUILD_PROCESSES AND NOT AQUAPATH_SANITIZE)
  foreach(case prefix deb)
    add_test(NAME install.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install.sh ${case} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
    set_tests_properties(install.${case} PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  endforeach()
endif()
