include(GoogleTest)
# One executable per test file keeps rebuilds small; ctest discovers every TEST.
file(GLOB AQUAPATH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${AQUAPATH_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE aquapath_core aquapath_idl GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE AQUAPATH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()

# The command line as a user meets it.
foreach(case posterior_json bad_scenario run_all)
  add_test(NAME cli.${case}
           COMMAND ${CMAKE_COMMAND} -D SIM=$<TARGET_FILE:aquapath-sim> -D SRC=${PROJECT_SOURCE_DIR}
                   -D OUT=${CMAKE_CURRENT_BINARY_DIR}/cli_${case} -D CASE=${case} -P ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.cmake)
endforeach()

# System tests: the real processes through deploy/run.sh (DDS on loopback, each run isolated by
# its own run name and domain).
add_executable(aquapath-inject system/inject.cpp)
target_link_libraries(aquapath-inject PRIVATE aquapath_dds)
foreach(case equality fault foreign realtime)
  add_test(NAME system.${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/system/distributed.sh ${case} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(system.${case} PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE)
endforeach()
