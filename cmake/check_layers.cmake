# The include direction of DESIGN.md, checked over the sources:
#   cmake -DSOURCE_DIR=<tree> -P cmake/check_layers.cmake
# Every folder of the library has a rank; a file may include files of its
# own rank or lower, never higher. The front ends (cli/, python/) share the
# top rank and do not include each other. A public header (a library's,
# outside an internal/ folder) never includes an internal one, so that the installed
# headers, which leave internal/ out, are whole. tests/ and benchmarks/ may
# include everything and are not scanned. Each violation is one line:
#   ident/support/error.h:3: includes "ident/model/robot_model.h": support may
#   not include model (a lower layer cannot call a higher one)
# and the script fails after listing them all.

if(NOT SOURCE_DIR)
  message(FATAL_ERROR "check_layers: expected -DSOURCE_DIR=<source tree>")
endif()

# Folder prefix -> rank, lowest first. A longer prefix wins.
set(layers
  "ident/support" 0
  "ident/model" 1
  "ident/dynamics" 2
  "ident/logs" 3
  "ident/estimation" 4
  "excitation" 5
  "reports" 6
  "tasks" 7
  "cli" 8
  "python" 8)

# Sets ${out_rank} and ${out_name} for a path relative to SOURCE_DIR, or
# -1 and "" when no layer holds it.
function(layer_of path out_rank out_name)
  set(rank -1)
  set(name "")
  set(best 0)
  list(LENGTH layers count)
  math(EXPR last "${count} - 1")
  foreach(i RANGE 0 ${last} 2)
    list(GET layers ${i} prefix)
    math(EXPR j "${i} + 1")
    list(GET layers ${j} r)
    string(LENGTH "${prefix}" len)
    string(SUBSTRING "${path}/" 0 ${len} head)
    string(SUBSTRING "${path}/" ${len} 1 sep)
    if(head STREQUAL prefix AND sep STREQUAL "/" AND len GREATER best)
      set(rank ${r})
      set(name ${prefix})
      set(best ${len})
    endif()
  endforeach()
  set(${out_rank} ${rank} PARENT_SCOPE)
  set(${out_name} "${name}" PARENT_SCOPE)
endfunction()

set(violations "")
file(GLOB_RECURSE sources RELATIVE "${SOURCE_DIR}"
     "${SOURCE_DIR}/ident/*.h" "${SOURCE_DIR}/ident/*.cc"
     "${SOURCE_DIR}/excitation/*.h" "${SOURCE_DIR}/excitation/*.cc"
     "${SOURCE_DIR}/reports/*.h" "${SOURCE_DIR}/reports/*.cc"
     "${SOURCE_DIR}/tasks/*.h" "${SOURCE_DIR}/tasks/*.cc"
     "${SOURCE_DIR}/cli/*.h" "${SOURCE_DIR}/cli/*.cc"
     "${SOURCE_DIR}/python/*.h" "${SOURCE_DIR}/python/*.cc")
list(SORT sources)
foreach(file IN LISTS sources)
  layer_of("${file}" from_rank from_name)
  if(from_rank EQUAL -1)
    list(APPEND violations
         "${file}: is in no layer (add its folder to cmake/check_layers.cmake)")
    continue()
  endif()
  set(from_public TRUE)
  if(file MATCHES "/internal/" OR NOT file MATCHES "\\.h$" OR
     from_rank EQUAL 8)  # a front end's headers are not installed
    set(from_public FALSE)
  endif()
  file(STRINGS "${SOURCE_DIR}/${file}" lines
       REGEX "^[ \t]*#[ \t]*include[ \t]*\"[^\"]+\"")
  file(READ "${SOURCE_DIR}/${file}" content)
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*" "\\1"
           included "${line}")
    # Its line number: the newlines before its first occurrence.
    string(FIND "${content}" "${line}" offset)
    string(SUBSTRING "${content}" 0 ${offset} before)
    string(REGEX MATCHALL "\n" newlines "${before}")
    list(LENGTH newlines number)
    math(EXPR number "${number} + 1")
    layer_of("${included}" to_rank to_name)
    if(to_rank EQUAL -1)
      continue()  # a header of another project, or of the same folder
    endif()
    set(where "${file}:${number}: includes \"${included}\"")
    if(to_rank GREATER from_rank)
      list(APPEND violations "${where}: ${from_name} may not include ${to_name} (a lower layer cannot call a higher one)")
    elseif(to_rank EQUAL from_rank AND NOT to_name STREQUAL from_name)
      list(APPEND violations "${where}: ${from_name} may not include ${to_name} (the front ends are independent)")
    elseif(from_public AND included MATCHES "/internal/")
      list(APPEND violations "${where}: a public header may not include an internal one (it would not be installed)")
    endif()
  endforeach()
endforeach()

if(violations)
  list(LENGTH violations count)
  string(REPLACE ";" "\n" text "${violations}")
  message("${text}")
  message(FATAL_ERROR "check_layers: ${count} include(s) against the layers of DESIGN.md")
endif()
