# The C++ tree formatted with its own .clang-format, by clang-format 14 (Debian bookworm's; another version formats
# differently). Run by ctest as format.clang_format; without clang-format-14 it reports itself skipped.
if(NOT CLANG_FORMAT)
  message("SKIPPED: clang-format-14 is not installed (./run test installs it)")
  return()
endif()
file(GLOB_RECURSE sources RELATIVE ${SOURCE_DIR}
     ${SOURCE_DIR}/src/*.cpp ${SOURCE_DIR}/src/*.h ${SOURCE_DIR}/include/*.h
     ${SOURCE_DIR}/tests/*.cpp ${SOURCE_DIR}/tests/*.h ${SOURCE_DIR}/bench/*.cpp ${SOURCE_DIR}/bench/*.h)
execute_process(COMMAND ${CLANG_FORMAT} --style=file --dry-run -Werror ${sources}
                WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE status ERROR_VARIABLE report)
if(NOT status EQUAL 0)
  string(LENGTH "${report}" length)
  if(length GREATER 4000)
    string(SUBSTRING "${report}" 0 4000 report)
  endif()
  message(FATAL_ERROR "${report}\nnot formatted: run clang-format-14 -i on the files named above")
endif()
list(LENGTH sources count)
message("${count} files formatted")
