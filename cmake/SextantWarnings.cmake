# One place for the warning policy of every Sextant target.
function(sextant_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
endfunction()
