# Every test file is its own executable, registered by the folder it lives in:
#   unit/      1 rank, label unit        (also run under ASan/UBSan in CI)
#   physics/   1 rank, label physics     (analytic and validation cases)
#   mpi/       2 ranks, label mpi        (1-rank vs 2-rank agreement inside one run)
#   stability/ 1 and 2 ranks, label stability
#   scale/     8 and 16 ranks (oversubscribed), label scale (agreement with 1 rank, restarts across
#              rank counts, neighbour-only communication)
find_package(GTest REQUIRED)
add_library(caldera_test_main STATIC test_main.cpp)
target_link_libraries(caldera_test_main PUBLIC caldera_lib GTest::gtest)
target_compile_definitions(caldera_test_main PUBLIC CALDERA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CALDERA_BINARY_DIR="${PROJECT_BINARY_DIR}")

set(MPIEXEC_ENV OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    OMPI_MCA_rmaps_base_oversubscribe=1 OMP_NUM_THREADS=1)

# The test <folder>/<stem>/np<n> runs the executable <folder>_<stem> on n ranks, for each n in ranks.
function(caldera_run_test folder stem label ranks timeout)
  foreach(n ${ranks})
    set(name ${folder}/${stem}/np${n})
    add_test(NAME ${name} COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${n}
             ${MPIEXEC_PREFLAGS} $<TARGET_FILE:${folder}_${stem}> ${MPIEXEC_POSTFLAGS}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(${name} PROPERTIES LABELS "${label}" TIMEOUT ${timeout}
                         ENVIRONMENT "${MPIEXEC_ENV}" PROCESSORS ${n})
  endforeach()
endfunction()

function(caldera_add_tests folder label ranks timeout)
  file(GLOB sources CONFIGURE_DEPENDS ${folder}/*.cpp)
  foreach(src ${sources})
    get_filename_component(stem ${src} NAME_WE)
    if(NOT TARGET ${folder}_${stem})
      add_executable(${folder}_${stem} ${src})
      target_link_libraries(${folder}_${stem} PRIVATE caldera_test_main)
    endif()
    caldera_run_test(${folder} ${stem} ${label} "${ranks}" ${timeout})
  endforeach()
endfunction()

caldera_add_tests(unit unit 1 120)
caldera_add_tests(physics physics 1 600)
# The analytic μ(I) cases on the incline also run on 2 ranks (their sums are over all ranks).
caldera_run_test(physics incline_bagnold physics 2 600)
caldera_run_test(physics incline_mu_of_i physics 2 600)
caldera_add_tests(mpi mpi 2 300)
# The leak stage of scripts/test.sh runs these under LeakSanitizer (build-asan, tests/lsan.supp): a
# representative subset of the mpi label: heat, both momentum integrators, a checkpoint written,
# restored and refused when damaged, the stop during set-up (errors thrown half-way), MPI
# discipline. Measured at load 3-17 on 2 cores: building them under ASan about 200 s of wall time
# at -j 2 (the library is the unit stage's), running them 105 s. The whole label would build 15
# executables and run partition_balance, grid_reuse and restart (minutes each under ASan).
foreach(stem heat_parallel mechanics_ranks checkpoint_restore_checks stop_during_setup mpi_discipline)
  set_tests_properties(mpi/${stem}/np2 PROPERTIES LABELS "mpi;leak")
endforeach()
caldera_add_tests(stability stability "1;2" 600)
caldera_add_tests(scale scale "8;16" 300)

# Scripted tests (shell): malformed scenes, kill during checkpoint, SIGTERM.
file(GLOB scripts CONFIGURE_DEPENDS scripted/*.sh)
foreach(script ${scripts})
  get_filename_component(stem ${script} NAME_WE)
  add_test(NAME scripted/${stem} COMMAND bash ${script} $<TARGET_FILE:caldera> ${PROJECT_SOURCE_DIR})
  set_tests_properties(scripted/${stem} PROPERTIES LABELS "scripted" TIMEOUT 300 SKIP_RETURN_CODE 77
                       ENVIRONMENT "${MPIEXEC_ENV}")
endforeach()
# The SIGTERM test runs a 200-frame scene four times and restarts three of them to the end: 10.7
# min measured at a load average of 12 on 2 cores. Label slow (ctest -LE slow leaves it out).
set_tests_properties(scripted/sigterm PROPERTIES LABELS "scripted;slow" TIMEOUT 1200)

# The portable build's kernel objects share no symbol with the rest (tests/isa_symbols.sh).
foreach(level avx2 avx512)
  if(TARGET caldera_isa_${level} AND NOT CALDERA_SANITIZE)  # sanitizers add their own symbols
    add_test(NAME unit/isa_symbols_${level} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/isa_symbols.sh ${level}
             "$<TARGET_OBJECTS:caldera_isa_${level}>" COMMAND_EXPAND_LISTS)
    set_tests_properties(unit/isa_symbols_${level} PROPERTIES LABELS unit TIMEOUT 60)
  endif()
endforeach()
