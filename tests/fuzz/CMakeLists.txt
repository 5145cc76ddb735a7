# The libFuzzer targets (issue 10): their own project and build folder, so the
# normal build never sees clang or the sanitizers.
#
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_C_COMPILER=clang-14 \
#         -DCMAKE_CXX_COMPILER=clang++-14
#   cmake --build build-fuzz -j 2
#   tests/fuzz/run.sh 60
#
# The library's sources are compiled once more, instrumented for coverage
# (fuzzer-no-link) and checked by AddressSanitizer and UndefinedBehavior-
# Sanitizer; any undefined behaviour stops the run (no recovery), so
# libFuzzer reports it as a crash with the input that caused it.
cmake_minimum_required(VERSION 3.18)
project(sunlit_fuzz LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_CXX_STANDARD 17)
if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (Debian's clang-14): "
                      "-DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
get_filename_component(SUNLIT_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(Threads REQUIRED)
find_package(embree 3 REQUIRED)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)

set(SUNLIT_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer)

file(GLOB SUNLIT_SOURCES CONFIGURE_DEPENDS
     ${SUNLIT_ROOT}/native/src/*/*.c
     ${SUNLIT_ROOT}/native/src/*/*.cpp)
add_library(sunlit_fuzz_library STATIC ${SUNLIT_SOURCES})
target_include_directories(sunlit_fuzz_library PUBLIC ${SUNLIT_ROOT}/native/include)
target_compile_definitions(sunlit_fuzz_library PRIVATE SUNLIT_BUILDING_LIBRARY
                           _POSIX_C_SOURCE=200809L)
target_compile_options(sunlit_fuzz_library PRIVATE -Wall -Wextra ${SUNLIT_SANITIZE}
                       -fsanitize=fuzzer-no-link)
target_link_libraries(sunlit_fuzz_library PUBLIC PkgConfig::OIIO embree Threads::Threads m)

# One executable per fuzz_*.c, linked with libFuzzer's main().
file(GLOB SUNLIT_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.c)
foreach(source ${SUNLIT_FUZZ_TARGETS})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_compile_definitions(${name} PRIVATE _POSIX_C_SOURCE=200809L)
  target_compile_options(${name} PRIVATE -Wall -Wextra ${SUNLIT_SANITIZE} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE ${SUNLIT_SANITIZE} -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE sunlit_fuzz_library)
  set_target_properties(${name} PROPERTIES LINKER_LANGUAGE CXX)
endforeach()

# fuzz_cli calls the CLI's own parsers and its sunpos command, so it
# compiles those sources of native/cli (not main.c, whose main() would clash
# with libFuzzer's), instrumented like the library.
target_sources(fuzz_cli PRIVATE ${SUNLIT_ROOT}/native/cli/cli_util.c
               ${SUNLIT_ROOT}/native/cli/place_options.c ${SUNLIT_ROOT}/native/cli/cmd_sunpos.c)
target_include_directories(fuzz_cli PRIVATE ${SUNLIT_ROOT}/native/cli)
target_link_libraries(fuzz_cli PRIVATE PkgConfig::CJSON)
