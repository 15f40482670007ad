# Interop with another vendor (ctest -R interop.cyclone, docs/dds.md "Cyclone DDS interop"): an
# Eclipse Cyclone DDS participant, its types generated at build time by Cyclone's idlc from
# idl/aquapath.idl, reads a distributed run's medium and results; one built from swapped.idl (a
# mismatched DepthUpdate) shows what a match by type name lets through.
# Needs cyclonedds-dev and cyclonedds-tools (deploy/setup.sh installs them). Without them the test
# is reported as skipped, except where AQUAPATH_REQUIRE_INTEROP=1 (deploy/test.sh, CI): a failure.
find_package(CycloneDDS CONFIG QUIET)
find_program(IDLC idlc)
set(interop_test ${CMAKE_CURRENT_SOURCE_DIR}/cyclone.sh)
if(NOT CycloneDDS_FOUND OR NOT IDLC)
  message(STATUS "Cyclone DDS (cyclonedds-dev, cyclonedds-tools) not found: interop.cyclone will be skipped")
  add_test(NAME interop.cyclone COMMAND bash ${interop_test} --absent)
  set_tests_properties(interop.cyclone PROPERTIES SKIP_REGULAR_EXPRESSION "^SKIP: ")
  return()
endif()
enable_language(C)

# idlc IDL OUTDIR [ARGS...]: the C types of IDL in OUTDIR (idlc_generate would put every
# variant in the same folder).
function(aquapath_idlc idl outdir)
  get_filename_component(name ${idl} NAME_WE)
  set(outputs ${outdir}/${name}.c ${outdir}/${name}.h)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${outdir}
    COMMAND ${IDLC} ${ARGN} -o ${outdir} ${idl}
    MAIN_DEPENDENCY ${idl}
    COMMENT "idlc ${ARGN} ${name}.idl"
    VERBATIM)
endfunction()

# exe IDL OUTDIR FULL [IDLC ARGS...]
function(aquapath_cyclone_reader exe idl outdir full)
  aquapath_idlc(${idl} ${outdir} ${ARGN})
  get_filename_component(name ${idl} NAME_WE)
  add_executable(${exe} cyclone_reader.cpp ${outdir}/${name}.c)
  # Generated code is not ours to fix.
  set_source_files_properties(${outdir}/${name}.c PROPERTIES COMPILE_OPTIONS -w)
  target_include_directories(${exe} SYSTEM PRIVATE ${outdir})
  target_compile_definitions(${exe} PRIVATE AQUAPATH_CYCLONE_TYPES="${name}.h" $<$<BOOL:${full}>:AQUAPATH_CYCLONE_FULL>)
  target_link_libraries(${exe} PRIVATE CycloneDDS::ddsc CLI11::CLI11 nlohmann_json::nlohmann_json)
endfunction()

# The user's reader of idl/aquapath.idl, and one of swapped.idl (a mismatched DepthUpdate), both
# with type information (idlc's default).
aquapath_cyclone_reader(aquapath-cyclone ${PROJECT_SOURCE_DIR}/idl/aquapath.idl ${CMAKE_CURRENT_BINARY_DIR}/full ON)
aquapath_cyclone_reader(aquapath-cyclone-swapped ${CMAKE_CURRENT_SOURCE_DIR}/swapped.idl
                        ${CMAKE_CURRENT_BINARY_DIR}/swapped OFF)

add_test(NAME interop.cyclone COMMAND bash ${interop_test} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(interop.cyclone PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
