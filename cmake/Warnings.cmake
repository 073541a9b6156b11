# Warnings for the project's own targets; -Werror when EXOREHAB_WERROR is on (CI).
function(exorehab_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wconversion
    -Wno-sign-conversion)
  if(EXOREHAB_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
