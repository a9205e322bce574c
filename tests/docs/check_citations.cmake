# Every file the project ships cites only files it ships: each markdown path
# in a source, test, script or document resolves from the repository root or
# from the citing file's folder, and nothing points outside the repository
# (the team's folder beside it) or at issue numbers: the project's users
# have neither. Run by ctest as docs.citations:
#   cmake -DROOT=<source dir> -P check_citations.cmake
if(NOT DEFINED ROOT)
  message(FATAL_ERROR "check_citations.cmake: pass -DROOT=<source dir>")
endif()

set(globs)
foreach(dir include src apps tests bench fuzz scripts docs cmake .ci data)
  list(APPEND globs ${ROOT}/${dir}/*)
endforeach()
file(GLOB_RECURSE files LIST_DIRECTORIES false ${globs})
list(APPEND files ${ROOT}/README.md ${ROOT}/CMakeLists.txt
  ${ROOT}/CMakePresets.json)
list(FILTER files EXCLUDE REGEX "\\.(csv|json|svg|png)$")
list(FILTER files EXCLUDE REGEX "/corpus/")

set(problems 0)
foreach(file IN LISTS files)
  if(file STREQUAL CMAKE_CURRENT_LIST_FILE)
    continue()
  endif()
  file(STRINGS ${file} lines ENCODING UTF-8)
  file(RELATIVE_PATH rel ${ROOT} ${file})
  get_filename_component(dir ${file} DIRECTORY)
  set(n 0)
  foreach(line IN LISTS lines)
    math(EXPR n "${n} + 1")
    if(line MATCHES "\\.\\./shared")
      message(SEND_ERROR "${rel}:${n}: points outside the repository, which users do not have")
      math(EXPR problems "${problems} + 1")
    endif()
    if(line MATCHES "[Ii]ssues? #?[0-9]")
      message(SEND_ERROR "${rel}:${n}: cites an issue number: say what it means instead")
      math(EXPR problems "${problems} + 1")
    endif()
    string(REGEX MATCHALL "[A-Za-z0-9_./-]*[A-Za-z0-9_-]\\.md" cited "${line}")
    foreach(path IN LISTS cited)
      if(NOT EXISTS ${ROOT}/${path} AND NOT EXISTS ${dir}/${path})
        message(SEND_ERROR "${rel}:${n}: cites ${path}, which the repository does not ship")
        math(EXPR problems "${problems} + 1")
      endif()
    endforeach()
  endforeach()
endforeach()

list(LENGTH files count)
if(problems GREATER 0)
  message(FATAL_ERROR "${problems} citation(s) of files the repository lacks, in ${count} files")
endif()
message(STATUS "citations: ${count} files, every cited file is in the repository")
