# `cmake --install`: the programs, the static library with its headers under include/caldera/
# (<folder>/<file>.hpp as in src/), the CMake package (CalderaConfig.cmake, the version file and the
# target Caldera::caldera) and the pkg-config file caldera.pc. tests/scripted/install.sh installs
# into a scratch prefix and builds a program against it.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(CALDERA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Caldera)

install(TARGETS caldera caldera-point RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS caldera_lib EXPORT CalderaTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY src/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/caldera FILES_MATCHING PATTERN "*.hpp")
install(EXPORT CalderaTargets NAMESPACE Caldera:: DESTINATION ${CALDERA_CMAKE_DIR})

configure_package_config_file(cmake/CalderaConfig.cmake.in ${PROJECT_BINARY_DIR}/CalderaConfig.cmake
  INSTALL_DESTINATION ${CALDERA_CMAKE_DIR} PATH_VARS CMAKE_INSTALL_INCLUDEDIR)
# 0.x: a minor version may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/CalderaConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/CalderaConfig.cmake ${PROJECT_BINARY_DIR}/CalderaConfigVersion.cmake
  DESTINATION ${CALDERA_CMAKE_DIR})

# caldera.pc names the prefix given at configure time; `cmake --install --prefix P` elsewhere
# rewrites it to P (install(CODE) sees the prefix of the install, not of the configure).
set(CALDERA_PC_DEFINES "")  # the Eigen alignment of the portable build (CMakeLists.txt)
if(CALDERA_EIGEN_ALIGN)
  set(CALDERA_PC_DEFINES "-D${CALDERA_EIGEN_ALIGN} ")
endif()
configure_file(cmake/caldera.pc.in ${PROJECT_BINARY_DIR}/caldera.pc.in @ONLY)
install(CODE "
  file(READ \"${PROJECT_BINARY_DIR}/caldera.pc.in\" pc)
  string(REGEX REPLACE \"^prefix=[^\\n]*\" \"prefix=\${CMAKE_INSTALL_PREFIX}\" pc \"\${pc}\")
  file(WRITE \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig/caldera.pc\" \"\${pc}\")
  message(STATUS \"Installing: \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig/caldera.pc\")")
