cmake_minimum_required(VERSION 3.20)
project(Caldera VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CALDERA_NATIVE "Optimise for the build machine's CPU" ON)
option(CALDERA_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

# Dependencies: Debian packages only (scripts/install-deps.sh).
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)   # PETSc.pc carries no MPI path: link MPI too
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "Caldera needs a parallel HDF5 (Debian: libhdf5-openmpi-dev)")
endif()
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)               # METIS has no CMake config on Debian
find_library(METIS_LIBRARY metis REQUIRED)
add_library(METIS::METIS UNKNOWN IMPORTED)                  # CalderaConfig.cmake makes the same
set_target_properties(METIS::METIS PROPERTIES IMPORTED_LOCATION ${METIS_LIBRARY}
                      INTERFACE_INCLUDE_DIRECTORIES ${METIS_INCLUDE_DIR})

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(CALDERA_NATIVE AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-march=native)
endif()
if(CALDERA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

file(GLOB_RECURSE CALDERA_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(caldera_lib STATIC ${CALDERA_SOURCES})
# The constitutive update's batched SVD (svdLanes) vectorises its square roots only when they need
# not set errno; nothing in Caldera reads errno. The whole library, so that moving a kernel to
# another file cannot lose it.
target_compile_options(caldera_lib PRIVATE -fno-math-errno)
set_target_properties(caldera_lib PROPERTIES OUTPUT_NAME caldera EXPORT_NAME caldera)
add_library(Caldera::caldera ALIAS caldera_lib)
# Installed, the headers are include/caldera/<folder>/<file>.hpp: `#include <caldera/core/types.hpp>`,
# and their own includes ("core/types.hpp") resolve through include/caldera.
target_include_directories(caldera_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
  $<INSTALL_INTERFACE:include/caldera> $<INSTALL_INTERFACE:include>)
target_compile_features(caldera_lib PUBLIC cxx_std_17)
target_link_libraries(caldera_lib PUBLIC PkgConfig::PETSC MPI::MPI_CXX Eigen3::Eigen
  HDF5::HDF5 yaml-cpp nlohmann_json::nlohmann_json METIS::METIS)

add_subdirectory(apps)
include(cmake/install.cmake)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
