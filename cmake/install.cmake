# `cmake --install BUILD [--prefix P]` and CPack (docs/dds.md, "Install and package"):
#   P/bin                     aquapath-sim, the DDS processes, aquapath-run (deploy/run.sh for P)
#   P/share/aquapath          scenarios/, experiments/ (aquapath-sim reproduce finds them from its
#                             own path), idl/aquapath.idl, deploy/ (run.sh, pki.sh, discovery_server_xml.sh,
#                             fastdds_profiles.xml: run.sh's default --profiles)
#   P/share/doc/aquapath      README.md and docs/
#   P/include/aquapath/core   the core libraries' headers;  P/lib: the core libraries (static)
#   P/lib/cmake/aquapath      find_package(aquapath): aquapath::geometry, model, planners, net,
#                             protocols, io, run, study
# `cpack -G DEB` (in BUILD) makes aquapath_<version>_<arch>.deb for Debian 12, installing to /usr.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(AQUAPATH_DATADIR ${CMAKE_INSTALL_DATADIR}/aquapath)
set(AQUAPATH_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/aquapath)

# Executables.
set(aquapath_programs aquapath-sim)
if(AQUAPATH_BUILD_PROCESSES)
  list(APPEND aquapath_programs aquapath-channel aquapath-node aquapath-robot aquapath-planner)
endif()
install(TARGETS ${aquapath_programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Data read at run time, relative to the prefix.
install(DIRECTORY deploy/scenarios deploy/experiments DESTINATION ${AQUAPATH_DATADIR})
install(FILES idl/aquapath.idl DESTINATION ${AQUAPATH_DATADIR}/idl)
if(AQUAPATH_BUILD_PROCESSES)
  install(PROGRAMS deploy/run.sh deploy/pki.sh deploy/discovery_server_xml.sh DESTINATION ${AQUAPATH_DATADIR}/deploy)
  install(FILES deploy/fastdds_profiles.xml DESTINATION ${AQUAPATH_DATADIR}/deploy)
  # aquapath-run: deploy/run.sh with this prefix's executables (found from its own location, so
  # the prefix can move).
  file(RELATIVE_PATH run_from_bin /${CMAKE_INSTALL_BINDIR} /${AQUAPATH_DATADIR}/deploy/run.sh)
  file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/aquapath-run CONTENT [=[#!/usr/bin/env bash
# deploy/run.sh of an installed aquapath: the processes are the ones next to this script.
bin="$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")" && pwd)"
export AQUAPATH_BIN="${AQUAPATH_BIN:-$bin}"
# run.sh's default --out is next to it (read-only here): ./out instead, unless --out is given.
for a in "$@"; do [[ "$a" == --out ]] && exec "$bin/@run_from_bin@" "$@"; done
[[ $# -ge 1 && "$1" != -h && "$1" != --help ]] && set -- "$@" --out out
exec "$bin/@run_from_bin@" "$@"
]=] @ONLY)
  install(PROGRAMS ${PROJECT_BINARY_DIR}/aquapath-run DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

# The core libraries, their headers and a package config.
set(aquapath_core geometry model planners net protocols io run study)
foreach(lib ${aquapath_core})
  set_target_properties(aquapath_${lib} PROPERTIES EXPORT_NAME ${lib})
endforeach()
list(TRANSFORM aquapath_core PREPEND aquapath_ OUTPUT_VARIABLE aquapath_core_targets)
install(TARGETS ${aquapath_core_targets} EXPORT aquapathTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/aquapath)
install(DIRECTORY core DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/aquapath FILES_MATCHING PATTERN "*.h")
install(EXPORT aquapathTargets NAMESPACE aquapath:: DESTINATION ${AQUAPATH_CMAKEDIR})
configure_package_config_file(cmake/aquapathConfig.cmake.in ${PROJECT_BINARY_DIR}/aquapathConfig.cmake
                              INSTALL_DESTINATION ${AQUAPATH_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/aquapathConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/aquapathConfig.cmake ${PROJECT_BINARY_DIR}/aquapathConfigVersion.cmake
        DESTINATION ${AQUAPATH_CMAKEDIR})

# The Debian package. Depends: what dpkg-shlibdeps finds the executables link (Fast DDS, yaml-cpp,
# spdlog, the C++ runtime) plus what the scripts run; the discovery server and openssl serve
# options of aquapath-run only; the -dev packages serve find_package(aquapath) only.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME aquapath)
set(CPACK_PACKAGE_VENDOR "aquapath")
set(CPACK_PACKAGE_CONTACT "aquapath maintainers <aquapath@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Underwater robot path planning through a network of depth-adjustable sensors")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "bash, util-linux, procps, findutils, mawk | gawk")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "fastdds-tools, openssl")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
    "libeigen3-dev, libcgal-dev, libyaml-cpp-dev, nlohmann-json3-dev, cmake, cyclonedds-tools")
include(CPack)
