# Installs the build into a fresh prefix and compiles a program against the
# installed headers alone (no source tree on the include path), both as C
# and as C++, linking the installed library: sunlit.h and every module
# header it includes must be installed. Run by ctest (install_headers):
#   cmake -DBUILD=<build dir> -DPREFIX=<scratch dir> -DCC=<c compiler>
#         -DCXX=<c++ compiler> -DSOURCE=<program.c>
#         -DSOURCE_INCLUDE=<native/include> -P install_check.cmake
file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD}" --prefix "${PREFIX}"
                RESULT_VARIABLE status OUTPUT_QUIET)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "cmake --install into ${PREFIX} failed (${status})")
endif()
file(GLOB installed RELATIVE "${PREFIX}/include" "${PREFIX}/include/sunlit*.h")
file(GLOB sources RELATIVE "${SOURCE_INCLUDE}" "${SOURCE_INCLUDE}/sunlit*.h")
list(SORT installed)
list(SORT sources)
if(NOT installed STREQUAL sources)
  message(FATAL_ERROR "installed headers (${installed}) are not native/include's (${sources})")
endif()
file(GLOB_RECURSE library "${PREFIX}/*/libsunlit.so")
if(NOT library)
  message(FATAL_ERROR "no libsunlit.so under ${PREFIX}")
endif()
list(GET library 0 library)
get_filename_component(library_dir "${library}" DIRECTORY)
foreach(compiler "${CC}" "${CXX}")
  if(compiler STREQUAL "${CXX}")
    set(language -x c++)
  else()
    set(language -x c -std=c11)
  endif()
  execute_process(COMMAND "${compiler}" ${language} -Wall -Wextra -Werror -pedantic
                          -I "${PREFIX}/include" "${SOURCE}" -x none "${library}"
                          "-Wl,-rpath,${library_dir}" -o "${PREFIX}/program"
                  RESULT_VARIABLE status ERROR_VARIABLE errors)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "${compiler} could not build against the installed headers:\n${errors}")
  endif()
  execute_process(COMMAND "${PREFIX}/program" RESULT_VARIABLE status OUTPUT_VARIABLE output)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "the program built against the installed library failed (${status}): ${output}")
  endif()
endforeach()
