cmake_minimum_required(VERSION 3.20)
project(Caldera VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Off (the default): one portable x86-64 binary whose hot kernels (*.isa.cpp) are compiled per
# instruction set and chosen at run time (src/core/isa.hpp). On: everything -march=native, which
# may stop with "illegal instruction" on another CPU.
option(CALDERA_NATIVE "Optimise the whole build for the build machine's CPU" OFF)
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
list(FILTER CALDERA_SOURCES EXCLUDE REGEX "\\.isa\\.cpp$")
file(GLOB_RECURSE CALDERA_ISA_SOURCES CONFIGURE_DEPENDS src/*.isa.cpp)
# The kernels of each instruction-set level, in their own namespace caldera::isa_<level>. Native:
# one level, compiled like the rest. Portable: x86-64 (SSE2), x86-64-v3 (AVX2, FMA) and
# x86-64-v4 (AVX-512; 512-bit vectors preferred, so that the 8-lane SVD batch is one register).
if(CALDERA_NATIVE)
  set(CALDERA_ISA_LEVELS default)
else()
  set(CALDERA_ISA_LEVELS default avx2 avx512)
endif()
set(CALDERA_ISA_FLAGS_default "")
set(CALDERA_ISA_FLAGS_avx2 -march=x86-64-v3)
set(CALDERA_ISA_FLAGS_avx512 -march=x86-64-v4 -mprefer-vector-width=512)
# Eigen aligns its fixed-size types to the widest vector a file is compiled for (16 bytes SSE2, 32
# AVX, 64 AVX-512): the levels' files would disagree on the layout of the types they share and on
# the alignment they may assume (an aligned AVX load of a 16-byte aligned matrix faults). One
# alignment for every file, and every program that includes Caldera's headers: 16 (Eigen then
# loads wider vectors unaligned).
if(NOT CALDERA_NATIVE)
  set(CALDERA_EIGEN_ALIGN EIGEN_MAX_ALIGN_BYTES=16)
endif()
set(CALDERA_ISA_OBJECTS "")
foreach(level ${CALDERA_ISA_LEVELS})
  add_library(caldera_isa_${level} OBJECT ${CALDERA_ISA_SOURCES})
  target_compile_options(caldera_isa_${level} PRIVATE -fno-math-errno ${CALDERA_ISA_FLAGS_${level}})
  # OMPI_SKIP_MPICXX: Open MPI's C++ bindings would put their inline virtual functions here too.
  target_compile_definitions(caldera_isa_${level} PRIVATE CALDERA_ISA_NS=isa_${level} OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX
                             ${CALDERA_EIGEN_ALIGN} $<$<BOOL:${CALDERA_SANITIZE}>:CALDERA_SANITIZE_BUILD>)
  target_include_directories(caldera_isa_${level} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(caldera_isa_${level} PRIVATE PkgConfig::PETSC MPI::MPI_CXX Eigen3::Eigen
    HDF5::HDF5 yaml-cpp nlohmann_json::nlohmann_json METIS::METIS)
  list(APPEND CALDERA_ISA_OBJECTS $<TARGET_OBJECTS:caldera_isa_${level}>)
endforeach()
add_library(caldera_lib STATIC ${CALDERA_SOURCES} ${CALDERA_ISA_OBJECTS})
target_compile_definitions(caldera_lib PUBLIC ${CALDERA_EIGEN_ALIGN})
if(CALDERA_NATIVE)
  target_compile_definitions(caldera_lib PRIVATE CALDERA_NATIVE_BUILD)
endif()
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
