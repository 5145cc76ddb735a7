cmake_minimum_required(VERSION 3.18)
project(sunlit VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# A compiler cache (Debian's ccache, in build.sh's packages) where one is
# installed: the four builds of ./build.sh test (Release, ASan, TSan, fuzz)
# then compile again only what changed since an earlier build on this
# machine, in any folder (a fresh clone included). Paths under the source
# tree are handed to the compiler relative to the build folder
# (CCACHE_BASEDIR) and the build folder is left out of the key
# (CCACHE_NOHASHDIR), so two clones share their objects; what the cache
# keeps is keyed by the preprocessed source, the compiler and every flag, so
# a hit is the object that compiling would make. SUNLIT_CCACHE=OFF compiles
# everything.
option(SUNLIT_CCACHE "compile through ccache where it is installed" ON)
if(SUNLIT_CCACHE AND NOT CMAKE_C_COMPILER_LAUNCHER)
  find_program(SUNLIT_CCACHE_PROGRAM ccache)
  if(SUNLIT_CCACHE_PROGRAM)
    set(SUNLIT_CCACHE_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}
        CCACHE_NOHASHDIR=1 ${SUNLIT_CCACHE_PROGRAM})
    set(CMAKE_C_COMPILER_LAUNCHER ${SUNLIT_CCACHE_LAUNCHER})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${SUNLIT_CCACHE_LAUNCHER})
  endif()
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
find_package(Threads REQUIRED)
# Embree 3 (Debian's libembree-dev): the ray tracing kernels of the device.
find_package(embree 3 REQUIRED)

set(SUNLIT_WARNINGS -Wall -Wextra -Werror)

# Sanitizer builds (docs/reliability.md; ./build.sh sanitize and tsan): every
# target, the library, the CLI, the tests and the benchmarks, compiled with
# the same sanitizers, each build in its own folder (build-asan/, build-tsan/)
# so the normal build/ is never instrumented. "address,undefined" also turns
# on LeakSanitizer; "thread" is ThreadSanitizer. Any finding stops the
# program (no recovery), so ctest reports it as a failure.
set(SUNLIT_SANITIZE "" CACHE STRING "sanitizers for every target: address,undefined or thread")
if(SUNLIT_SANITIZE)
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SUNLIT_SANITIZE needs clang (Debian's clang-14): "
                        "-DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # UBSan's vptr and function checks (C++ dynamic types, calls through
  # function pointers of C++ types) need its C++ runtime, which a C
  # executable's link does not bring; the C++ files only call OpenImageIO,
  # whose objects are not instrumented, and hand it a creator function, so
  # nothing of the library's own is lost.
  add_compile_options(-fsanitize=${SUNLIT_SANITIZE} -fno-sanitize-recover=all
                      -fno-sanitize=vptr -fno-sanitize=function -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${SUNLIT_SANITIZE})
endif()

# The library: every module folder under native/src contributes its sources.
file(GLOB SUNLIT_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/native/src/*/*.c
     ${CMAKE_SOURCE_DIR}/native/src/*/*.cpp)
# Modules left out of a partial build (a semicolon list of folder names), for
# working on one module while another does not compile yet.
set(SUNLIT_EXCLUDE_MODULES "" CACHE STRING "native/src module folders to leave out")
foreach(module ${SUNLIT_EXCLUDE_MODULES})
  list(FILTER SUNLIT_SOURCES EXCLUDE REGEX "/native/src/${module}/")
endforeach()
# The sources are compiled once, as an object library that both the shared
# library and the white-box tests (below) link.
add_library(sunlit_objects OBJECT ${SUNLIT_SOURCES})
target_include_directories(sunlit_objects PUBLIC ${CMAKE_SOURCE_DIR}/native/include)
target_compile_definitions(sunlit_objects PRIVATE SUNLIT_BUILDING_LIBRARY _POSIX_C_SOURCE=200809L)
target_compile_options(sunlit_objects PRIVATE ${SUNLIT_WARNINGS})
set_target_properties(sunlit_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(sunlit_objects PUBLIC PkgConfig::OIIO embree Threads::Threads m)
add_library(sunlit SHARED $<TARGET_OBJECTS:sunlit_objects>)
target_include_directories(sunlit PUBLIC ${CMAKE_SOURCE_DIR}/native/include)
set_target_properties(sunlit PROPERTIES
  LINKER_LANGUAGE CXX
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})
target_link_libraries(sunlit PRIVATE PkgConfig::OIIO embree Threads::Threads m)
# Every symbol resolved at link time, except in sanitizer builds: there the
# sanitizers' runtime is linked into the executables and the library's calls
# into it stay undefined until then.
if(NOT SUNLIT_SANITIZE)
  target_link_options(sunlit PRIVATE -Wl,--no-undefined)
endif()

# The CLI: a thin main() over the public API only (no internal headers). Its
# sources but main.c are an object library too, for the tests of its parts
# and the tests' fork server (sunlit_cli_main, cli_main.c).
# farm_merge.cpp, the farm's tile merge, calls OpenImageIO's C++ API itself.
file(GLOB SUNLIT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/native/cli/*.c
     ${CMAKE_SOURCE_DIR}/native/cli/*.cpp)
list(FILTER SUNLIT_CLI_SOURCES EXCLUDE REGEX "/native/cli/main\\.c$")
add_library(sunlit_cli_objects OBJECT ${SUNLIT_CLI_SOURCES})
target_compile_definitions(sunlit_cli_objects PRIVATE _POSIX_C_SOURCE=200809L)
target_compile_options(sunlit_cli_objects PRIVATE ${SUNLIT_WARNINGS})
target_include_directories(sunlit_cli_objects PUBLIC ${CMAKE_SOURCE_DIR}/native/include
                           ${CMAKE_SOURCE_DIR}/native/cli)
target_link_libraries(sunlit_cli_objects PUBLIC PkgConfig::CJSON PkgConfig::OIIO)
# `sunlit farm` finds the add-on's farm tool in the source tree it was built
# from when it is not beside the executable (a build folder elsewhere).
set_source_files_properties(${CMAKE_SOURCE_DIR}/native/cli/cmd_farm.c PROPERTIES
  COMPILE_DEFINITIONS "SUNLIT_SOURCE_ADDON_DIR=\"${CMAKE_SOURCE_DIR}/addon\"")
add_executable(sunlit_cli ${CMAKE_SOURCE_DIR}/native/cli/main.c)
set_target_properties(sunlit_cli PROPERTIES OUTPUT_NAME sunlit LINKER_LANGUAGE CXX)
target_compile_definitions(sunlit_cli PRIVATE _POSIX_C_SOURCE=200809L)
target_compile_options(sunlit_cli PRIVATE ${SUNLIT_WARNINGS})
target_link_libraries(sunlit_cli PRIVATE sunlit_cli_objects sunlit PkgConfig::CJSON m)

# The tests' fork server (tests/fork_server/, docs/reliability.md "The
# program's start, paid once"): `sunlit-fork-server` loads the library and
# the CLI once and forks a child per command; `sunlit-forked`, which the
# Python tests run as SUNLIT_CLI, hands it each command line. Neither is
# installed.
add_executable(sunlit_fork_server ${CMAKE_SOURCE_DIR}/tests/fork_server/fork_server.c)
set_target_properties(sunlit_fork_server PROPERTIES OUTPUT_NAME sunlit-fork-server
                      LINKER_LANGUAGE CXX)
target_compile_options(sunlit_fork_server PRIVATE ${SUNLIT_WARNINGS})
target_link_libraries(sunlit_fork_server PRIVATE sunlit_cli_objects sunlit PkgConfig::CJSON m)
add_executable(sunlit_forked_cli ${CMAKE_SOURCE_DIR}/tests/fork_server/forked_cli.c)
set_target_properties(sunlit_forked_cli PROPERTIES OUTPUT_NAME sunlit-forked)
target_compile_options(sunlit_forked_cli PRIVATE ${SUNLIT_WARNINGS})

# Public headers: sunlit.h, the one header users include, and the module
# headers it includes (docs/api.md, "Headers"). Installed with the library
# and the CLI (cmake --install build --prefix DIR).
include(GNUInstallDirs)
file(GLOB SUNLIT_PUBLIC_HEADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/native/include/sunlit*.h)
install(TARGETS sunlit LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS sunlit_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${SUNLIT_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The AddressSanitizer build's pytest run (library_pytest_sanitized, below)
# preloads clang's shared ASan runtime into Python; the CLI those tests start
# inherits the preload, and an executable with the static runtime refuses a
# second one. So in that build the CLI links the same shared runtime
# (-shared-libasan), found again through its rpath when nothing preloads it.
if(SUNLIT_SANITIZE MATCHES "address")
  execute_process(COMMAND ${CMAKE_C_COMPILER}
                          -print-file-name=libclang_rt.asan-${CMAKE_SYSTEM_PROCESSOR}.so
                  OUTPUT_VARIABLE SUNLIT_ASAN_RUNTIME OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(EXISTS "${SUNLIT_ASAN_RUNTIME}")
    get_filename_component(SUNLIT_ASAN_RUNTIME_DIR "${SUNLIT_ASAN_RUNTIME}" DIRECTORY)
    foreach(program sunlit_cli sunlit_fork_server sunlit_forked_cli)
      target_link_options(${program} PRIVATE -shared-libasan
                          "-Wl,-rpath,${SUNLIT_ASAN_RUNTIME_DIR}")
    endforeach()
  else()
    set(SUNLIT_ASAN_RUNTIME "")
  endif()
endif()

# C tests: one executable per tests/c/test_*.c, each a ctest. Most link the
# shared library and see the public API only; the white-box tests listed here
# link the object library and may include internal headers (native/src).
set(SUNLIT_WHITEBOX_TESTS test_device test_sampling test_environment_fast
    test_environment_interpolation test_scene_fast
    test_render_parts test_integrator test_integrator_chain test_sampler test_procedural
    test_node_frames test_terminator test_texture_fast test_shadow_catcher test_light_passes
    test_light_path_controls test_light_tree)
# Tests of the CLI's own parts (native/cli), linking its object library.
set(SUNLIT_CLI_TESTS test_probe_scene test_farm_merge)
# The tests that read SUNLIT_TEST_DATA_DIR or SUNLIT_TEST_OUTPUT_DIR.
set(SUNLIT_TESTS_WITH_FOLDERS test_farm_merge test_procedural test_render_regression
    test_shading)
enable_testing()
# A test's timeout stops a hung test, never judges a slow one. A sanitizer
# build's tests run several times slower, and ./build.sh test runs them at
# the lowest priority beside the Blender tests: they get four times as long.
set(SUNLIT_TEST_TIMEOUT 300)
if(SUNLIT_SANITIZE)
  set(SUNLIT_TEST_TIMEOUT 1200)
endif()
file(GLOB SUNLIT_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/c/test_*.c)
foreach(test_source ${SUNLIT_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source})
  target_compile_definitions(${test_name} PRIVATE _POSIX_C_SOURCE=200809L)
  # The folders, only where a test reads them: a definition that names this
  # clone's path would keep the others from the compiler cache.
  if(test_name IN_LIST SUNLIT_TESTS_WITH_FOLDERS)
    target_compile_definitions(${test_name} PRIVATE
      SUNLIT_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
      SUNLIT_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test_output")
  endif()
  target_compile_options(${test_name} PRIVATE ${SUNLIT_WARNINGS})
  target_include_directories(${test_name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/c)
  if(test_name IN_LIST SUNLIT_CLI_TESTS)
    target_link_libraries(${test_name} PRIVATE sunlit_cli_objects sunlit m)
    set_target_properties(${test_name} PROPERTIES LINKER_LANGUAGE CXX)
  elseif(test_name IN_LIST SUNLIT_WHITEBOX_TESTS)
    target_include_directories(${test_name} PRIVATE ${CMAKE_SOURCE_DIR}/native/src)
    target_link_libraries(${test_name} PRIVATE sunlit_objects m)
    set_target_properties(${test_name} PROPERTIES LINKER_LANGUAGE CXX)
  else()
    target_link_libraries(${test_name} PRIVATE sunlit m)
  endif()
  add_test(NAME ${test_name} COMMAND ${test_name})
  set_tests_properties(${test_name} PROPERTIES TIMEOUT ${SUNLIT_TEST_TIMEOUT})
endforeach()
# The integrator's estimators once more with the Sobol sampler.
add_test(NAME test_integrator_sobol COMMAND test_integrator --sobol)
set_tests_properties(test_integrator_sobol PROPERTIES TIMEOUT ${SUNLIT_TEST_TIMEOUT})
# ctest -j starts the dearest tests first: these are the longest (their
# times in docs/reliability.md, "The whole test run"), so that they overlap
# the short ones instead of running alone at the end. ctest learns the
# costs itself (Testing/Temporary/CTestCostData.txt), but only from an
# earlier run in the same folder, which CI's fresh clone has not.
set_tests_properties(test_material test_brdf test_render test_render_regression
                     PROPERTIES COST 100)

# Each public header compiled alone, as C11 and as C++11, warnings as
# errors (tests/headers/header_alone.in): a header that misses an include
# or C linkage fails the build, and its ctest names it. Then the installed
# headers and library alone build and run a program (install_headers).
# In the normal build only: what they check does not change under a
# sanitizer, and a sanitizer build would link 22 more programs.
if(NOT SUNLIT_SANITIZE)
  foreach(header_path ${SUNLIT_PUBLIC_HEADERS})
    get_filename_component(header ${header_path} NAME)
    get_filename_component(header_name ${header_path} NAME_WE)
    set(SUNLIT_HEADER ${header})
    foreach(language c cpp)
      set(alone ${CMAKE_BINARY_DIR}/header_alone/${header_name}.${language})
      configure_file(${CMAKE_SOURCE_DIR}/tests/headers/header_alone.in ${alone} @ONLY)
      set(target header_alone_${header_name}_${language})
      add_executable(${target} ${alone})
      target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR}/native/include)
      target_compile_options(${target} PRIVATE ${SUNLIT_WARNINGS} -pedantic)
      set_target_properties(${target} PROPERTIES C_STANDARD 11 CXX_STANDARD 11 CXX_EXTENSIONS OFF)
      add_test(NAME ${target} COMMAND ${target})
    endforeach()
  endforeach()
  add_test(NAME install_headers
           COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR}
                   -DPREFIX=${CMAKE_BINARY_DIR}/install_check
                   -DCC=${CMAKE_C_COMPILER} -DCXX=${CMAKE_CXX_COMPILER}
                   -DSOURCE=${CMAKE_SOURCE_DIR}/tests/headers/installed_program.c
                   -DSOURCE_INCLUDE=${CMAKE_SOURCE_DIR}/native/include
                   -P ${CMAKE_SOURCE_DIR}/tests/headers/install_check.cmake)
endif()

# The device test once more under valgrind, when Debian's valgrind is
# there: threads, pools and devices created and destroyed must leak nothing
# (the default pool's threads live as long as the process, so "possibly
# lost" thread stacks are not counted).
find_program(SUNLIT_VALGRIND valgrind)
if(SUNLIT_VALGRIND AND NOT SUNLIT_SANITIZE)
  add_test(NAME test_device_valgrind
           COMMAND ${SUNLIT_VALGRIND} -q --child-silent-after-fork=yes --leak-check=full
                   --errors-for-leak-kinds=definite,indirect --error-exitcode=3
                   $<TARGET_FILE:test_device>)
  set_tests_properties(test_device_valgrind PROPERTIES TIMEOUT 600 COST 200)
endif()

# In a sanitizer build the pytest files that drive the CLI only run once more
# against the instrumented CLI, as one more ctest (with LeakSanitizer).
find_program(SUNLIT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
# With pytest-xdist (Debian's python3-pytest-xdist, in build.sh's packages)
# those pytest runs take a worker per core, a file per worker (its module
# fixtures made once): library_pytest_sanitized alone is the longest test
# of the ASan build, most of it on one thread (docs/reliability.md).
set(SUNLIT_PYTEST_WORKERS)
if(SUNLIT_PYTHON)
  execute_process(COMMAND ${SUNLIT_PYTHON} -c "import xdist"
                  RESULT_VARIABLE SUNLIT_XDIST_MISSING OUTPUT_QUIET ERROR_QUIET)
  if(SUNLIT_XDIST_MISSING EQUAL 0)
    set(SUNLIT_PYTEST_WORKERS -n auto --dist loadfile)
  endif()
endif()
set(SUNLIT_CLI_ONLY_PYTESTS
    ${CMAKE_SOURCE_DIR}/tests/py/test_cli_arguments.py
    ${CMAKE_SOURCE_DIR}/tests/py/test_cli_hostile_files.py
    ${CMAKE_SOURCE_DIR}/tests/py/test_blender_worlds.py)
# cli_pytest_sanitized starts the real program at each command, which ends
# with LeakSanitizer's check; library_pytest_sanitized (below, leak checks
# off) starts it through the fork server, as ./build.sh's pytest stage does
# (tests/fork_server/fork_server.c says why a fork cannot be leak-checked).
set(SUNLIT_FORK_SERVER_RUN ${CMAKE_SOURCE_DIR}/tests/fork_server/with_fork_server.sh
    ${CMAKE_BINARY_DIR})
if(SUNLIT_SANITIZE AND SUNLIT_PYTHON)
  add_test(NAME cli_pytest_sanitized
           COMMAND ${CMAKE_SOURCE_DIR}/tests/sanitizers/without_reports.sh
                   ${CMAKE_BINARY_DIR}/sanitizer-reports/cli_pytest
                   ${SUNLIT_PYTHON} -m pytest -q -p no:cacheprovider ${SUNLIT_PYTEST_WORKERS}
                   ${SUNLIT_CLI_ONLY_PYTESTS})
  # The longest tests of a sanitizer build start first (ctest -j runs the
  # dearest first), so that they overlap the C tests instead of ending alone.
  set_tests_properties(cli_pytest_sanitized PROPERTIES TIMEOUT 2400 COST 5000)
endif()

# In a sanitizer build every test runs with the options and suppressions of
# tests/sanitizers/ (why each suppression is there is written beside it).
if(SUNLIT_SANITIZE)
  set(SUNLIT_SANITIZER_DIR ${CMAKE_SOURCE_DIR}/tests/sanitizers)
  get_property(SUNLIT_ALL_TESTS DIRECTORY PROPERTY TESTS)
  set_tests_properties(${SUNLIT_ALL_TESTS} PROPERTIES ENVIRONMENT
    "SUNLIT_CLI=$<TARGET_FILE:sunlit_cli>;\
ASAN_OPTIONS=halt_on_error=1:abort_on_error=0:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1;\
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:suppressions=${SUNLIT_SANITIZER_DIR}/ubsan.supp;\
LSAN_OPTIONS=suppressions=${SUNLIT_SANITIZER_DIR}/lsan.supp:print_suppressions=0;\
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=${SUNLIT_SANITIZER_DIR}/tsan.supp")
endif()

# In the AddressSanitizer build the rest of the pytest suite (all but the
# three files above) runs once more with the instrumented library loaded into
# Python through ctypes, less the tests marked python_side (the farm's Python
# through fake Slurm commands) and statistical (a verdict over many samples
# of paths cheaper tests take): tests/py/conftest.py. Debian's Python is
# not instrumented, so the shared ASan runtime (which carries UBSan's handlers
# too) is preloaded into it; the tests' children inherit it (Python ones, and
# the CLI, linked with that same runtime above). LeakSanitizer is off for this
# one test: it would report the interpreter's own allocations at exit (the C
# tests and cli_pytest_sanitized keep it).
if(SUNLIT_SANITIZE MATCHES "address" AND SUNLIT_PYTHON AND SUNLIT_ASAN_RUNTIME)
  list(TRANSFORM SUNLIT_CLI_ONLY_PYTESTS PREPEND "--ignore=" OUTPUT_VARIABLE SUNLIT_PYTEST_IGNORES)
  # Every report of every process fails it (tests/sanitizers/without_reports.sh):
  # an interpreter's teardown reports after pytest has counted its tests.
  add_test(NAME library_pytest_sanitized
           COMMAND ${SUNLIT_SANITIZER_DIR}/without_reports.sh
                   ${CMAKE_BINARY_DIR}/sanitizer-reports/library_pytest
                   ${SUNLIT_FORK_SERVER_RUN} ${SUNLIT_PYTHON} -m pytest -q -p no:cacheprovider ${SUNLIT_PYTEST_WORKERS}
                   -m "not python_side and not statistical"
                   ${CMAKE_SOURCE_DIR}/tests/py ${SUNLIT_PYTEST_IGNORES})
  set_tests_properties(library_pytest_sanitized PROPERTIES TIMEOUT 3600 COST 10000
    ENVIRONMENT_MODIFICATION
      "LD_PRELOAD=set:${SUNLIT_ASAN_RUNTIME};SUNLIT_LIBRARY=set:$<TARGET_FILE:sunlit>;\
SUNLIT_CLI=set:$<TARGET_FILE:sunlit_cli>;\
ASAN_OPTIONS=set:halt_on_error=1:abort_on_error=0:detect_leaks=0:strict_string_checks=1:check_initialization_order=1;\
UBSAN_OPTIONS=set:halt_on_error=1:print_stacktrace=1:suppressions=${SUNLIT_SANITIZER_DIR}/ubsan.supp")
endif()

# Benchmarks are built, never run by the tests. Most see the public API
# only; the white-box ones listed here link the object library (the
# throughput benchmark replays the integrator's own rays through Embree,
# the extraction benchmark picks the integrator's sampling strategy, the
# environment benchmark times the tracer's float fast paths).
# The sanitizer builds of ./build.sh test leave them out (SUNLIT_BENCHMARKS
# OFF): no benchmark runs under a sanitizer, so compiling them there is
# time the run does not need.
option(SUNLIT_BENCHMARKS "build the benchmarks of bench/" ON)
set(SUNLIT_WHITEBOX_BENCHES bench_throughput bench_extraction bench_environment)
set(SUNLIT_BENCHES)
if(SUNLIT_BENCHMARKS)
  file(GLOB SUNLIT_BENCHES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/bench_*.c)
endif()
foreach(bench_source ${SUNLIT_BENCHES})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source})
  target_compile_definitions(${bench_name} PRIVATE _POSIX_C_SOURCE=200809L)
  target_compile_options(${bench_name} PRIVATE ${SUNLIT_WARNINGS})
  if(bench_name IN_LIST SUNLIT_WHITEBOX_BENCHES)
    target_include_directories(${bench_name} PRIVATE ${CMAKE_SOURCE_DIR}/native/src)
    target_link_libraries(${bench_name} PRIVATE sunlit_objects m)
    set_target_properties(${bench_name} PROPERTIES LINKER_LANGUAGE CXX)
  else()
    target_link_libraries(${bench_name} PRIVATE sunlit m)
  endif()
endforeach()
