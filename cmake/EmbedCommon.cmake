# Helpers shared by the embedding scripts (run with cmake -P).

# gv_raw_string_literals(TEXT OUT): TEXT as adjacent C++ raw string literals, byte-exact, split
# every 8000 characters because compilers cap one literal's length.
function(gv_raw_string_literals text out)
  string(LENGTH "${text}" len)
  set(pieces "")
  set(pos 0)
  while(pos LESS len)
    string(SUBSTRING "${text}" ${pos} 8000 piece)
    string(APPEND pieces "R\"gvtext(${piece})gvtext\"\n")
    math(EXPR pos "${pos} + 8000")
  endwhile()
  if(pieces STREQUAL "")
    set(pieces "\"\"")
  endif()
  set(${out} "${pieces}" PARENT_SCOPE)
endfunction()

# gv_write_if_changed(FILE CONTENT): keeps the timestamp (and so the build) when nothing changed.
function(gv_write_if_changed file content)
  if(EXISTS ${file})
    file(READ ${file} old)
    if(old STREQUAL content)
      return()
    endif()
  endif()
  file(WRITE ${file} "${content}")
endfunction()
