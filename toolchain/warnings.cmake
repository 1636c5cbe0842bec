# SPDX-License-Identifier: MIT
# strider::warnings: the warning set every project target links PRIVATE.
add_library(strider_warnings INTERFACE)
add_library(strider::warnings ALIAS strider_warnings)
target_compile_options(strider_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Werror=return-type -Werror=uninitialized)
if(STRIDER_WERROR)
  target_compile_options(strider_warnings INTERFACE -Werror)
endif()
