# SPDX-License-Identifier: MIT
# STRIDER_SANITIZE=address,undefined | thread: applied to every target of the build.
if(STRIDER_SANITIZE)
  if(STRIDER_SANITIZE MATCHES "thread" AND STRIDER_SANITIZE MATCHES "address")
    message(FATAL_ERROR "STRIDER_SANITIZE: thread cannot be combined with address (got '${STRIDER_SANITIZE}')")
  endif()
  add_compile_options(-fsanitize=${STRIDER_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${STRIDER_SANITIZE})
  add_compile_definitions(STRIDER_SANITIZED=1)
  # GCC 12's -Wmaybe-uninitialized reports false positives inside libstdc++ (std::regex, std::function) once the
  # sanitizer instrumentation changes inlining; -Werror would stop the build on code that is not ours.
  add_compile_options(-Wno-maybe-uninitialized)
endif()
