# SPDX-License-Identifier: MIT
# hal/lcm: the operator link over LCM. Message types (messages/*.lcm) generated at build time by lcm-gen: C++ headers
# for the protocol and the comms thread, and, when a JDK is there, Java classes and strider_lcm.jar for lcm-spy.
# libsodium provides HMAC-SHA256 and the random ids. Linux headers and these libraries are allowed here, not in hal/.
find_program(LCM_GEN lcm-gen)
find_path(LCM_INCLUDE_DIR lcm/lcm-cpp.hpp)
find_library(LCM_LIBRARY lcm)
# lcm.pc names glib-2.0, whose -dev package liblcm-dev does not pull in; the library and headers need no glib here.
if(NOT LCM_GEN OR NOT LCM_INCLUDE_DIR OR NOT LCM_LIBRARY)
  message(FATAL_ERROR "LCM not found (lcm-gen: ${LCM_GEN}, headers: ${LCM_INCLUDE_DIR}, library: ${LCM_LIBRARY}): "
                      "tools/setup installs liblcm-dev and liblcm-bin")
endif()
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET GLOBAL libsodium)

set(STRIDER_LCM_FILES command_t obstacles_t telemetry_t event_t)
set(STRIDER_LCM_STRUCTS command_t obstacle_t obstacles_t footstep_t telemetry_t event_t)  # obstacle_t, footstep_t: nested
list(TRANSFORM STRIDER_LCM_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/messages/ OUTPUT_VARIABLE lcm_files)
list(TRANSFORM lcm_files APPEND .lcm)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
list(TRANSFORM STRIDER_LCM_STRUCTS PREPEND ${gen}/cpp/strider_lcm/ OUTPUT_VARIABLE lcm_headers)
list(TRANSFORM lcm_headers APPEND .hpp)
add_custom_command(OUTPUT ${lcm_headers}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${gen}/cpp ${lcm_files}
  DEPENDS ${lcm_files} COMMENT "lcm-gen: C++ operator-link types" VERBATIM)
add_custom_target(strider_lcm_cpp_gen DEPENDS ${lcm_headers})
# Generated code is included as a system header (its style is lcm-gen's, not ours).
add_library(strider_lcm_types INTERFACE)
add_library(strider::lcm_types ALIAS strider_lcm_types)
target_include_directories(strider_lcm_types SYSTEM INTERFACE ${gen}/cpp ${LCM_INCLUDE_DIR})
add_dependencies(strider_lcm_types strider_lcm_cpp_gen)
# GCC's -fsanitize=vptr (part of undefined) breaks LCM 1.3.1's C++ subscription callbacks (lcm-cpp-impl.hpp:
# cb_func's static_cast of its void* user data): the handler is called on a wrong, then null, object. A 10-line
# memq:// program shows it with g++ -fsanitize=undefined, and not with -fno-sanitize=vptr nor with clang; so the
# code that uses LCM leaves out that one check (the rest of UBSan, and ASan, stay on).
if(STRIDER_SANITIZE MATCHES "undefined")
  target_compile_options(strider_lcm_types INTERFACE -fno-sanitize=vptr)
endif()

# The protocol (both ends: robot and strider-ctl): no LCM runtime, only the generated codecs.
strider_add_library(NAME hal_lcm_protocol SRCS protocol.cpp DEPS strider::core strider::lcm_types
                    PRIVATE_DEPS PkgConfig::SODIUM)
# The robot side: mailbox (RT half), obstacle source, comms thread.
strider_add_library(NAME hal_lcm SRCS lcm_comms.cpp lcm_obstacle_source.cpp
                    DEPS strider::hal strider::hal_lcm_protocol ${LCM_LIBRARY} Threads::Threads
                    PRIVATE_DEPS PkgConfig::SODIUM)

# Java types for lcm-spy (CLASSPATH=build/hal/lcm/strider_lcm.jar lcm-spy), when liblcm-java and a JDK are there.
find_package(Java COMPONENTS Development QUIET)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
if(Java_JAVAC_EXECUTABLE AND Java_JAR_EXECUTABLE AND LCM_JAR)
  list(TRANSFORM STRIDER_LCM_STRUCTS PREPEND ${gen}/java/strider_lcm/ OUTPUT_VARIABLE java_srcs)
  list(TRANSFORM java_srcs APPEND .java)
  set(jar ${CMAKE_CURRENT_BINARY_DIR}/strider_lcm.jar)
  add_custom_command(OUTPUT ${jar}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${gen}/java ${gen}/classes
    COMMAND ${LCM_GEN} --java --jpath ${gen}/java ${lcm_files}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/classes
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${gen}/classes ${java_srcs}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${jar} -C ${gen}/classes .
    DEPENDS ${lcm_files} COMMENT "lcm-gen + javac: strider_lcm.jar for lcm-spy" VERBATIM)
  add_custom_target(strider_lcm_jar ALL DEPENDS ${jar})
else()
  message(STATUS "strider_lcm.jar (lcm-spy types) not built: needs liblcm-java and a JDK (javac, jar)")
endif()
