# SPDX-License-Identifier: MIT
# The robot image: install rules (component "firmware": strider-fw, model, params + topology, scenarios, CAN
# bring-up, systemd units), the MANIFEST written at install time (toolchain/manifest.cmake) and CPack's .deb
# `strider-fw`. Included last from the top-level CMakeLists.txt, so every target exists and the manifest rule runs
# after the rules it hashes.
#   cmake --build build --target package        -> build/packages/strider-fw_<version>_<arch>.deb
if(STRIDER_CONTROL_ONLY OR CMAKE_CROSSCOMPILING)
  return()  # control-only and cross builds make no image
endif()

# Layout of the package (Debian paths: systemd finds units in /usr/lib/systemd/system; DataDir() finds
# <exe>/../share/strider).
set(STRIDER_IMAGE_PREFIX "/usr")
set(STRIDER_IMAGE_BINDIR "${STRIDER_IMAGE_PREFIX}/bin")
set(STRIDER_IMAGE_DATADIR "${STRIDER_IMAGE_PREFIX}/share/strider")
set(STRIDER_IMAGE_LIBEXECDIR "${STRIDER_IMAGE_PREFIX}/lib/strider")
set(STRIDER_IMAGE_TOPOLOGY "${PROJECT_SOURCE_DIR}/firmware/params/can_topology.yaml" CACHE FILEPATH
    "CAN topology whose interfaces strider-can.service brings up")
set(STRIDER_CAN_RESTART_MS 100 CACHE STRING "CAN bus-off auto restart [ms] (unless the topology's bus sets restart_ms)")
set(STRIDER_CAN_TXQUEUELEN 1000 CACHE STRING "CAN interface tx queue length [frames] (unless the bus sets txqueuelen)")
set(deploy_src "${PROJECT_SOURCE_DIR}/firmware/deploy")
set(image_dir "${CMAKE_BINARY_DIR}/image")
file(MAKE_DIRECTORY "${image_dir}")

# ---- version: <project version>+<commits>.g<sha>[.dirty]; the commit is the one --version prints ----
find_package(Git QUIET)
set(STRIDER_IMAGE_COMMIT "unknown")
set(STRIDER_IMAGE_COMMITS "0")
set(STRIDER_IMAGE_TREE "unknown (no git)")
if(GIT_FOUND AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${PROJECT_SOURCE_DIR}" rev-parse --short=12 HEAD
                  OUTPUT_VARIABLE STRIDER_IMAGE_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${PROJECT_SOURCE_DIR}" rev-list --count HEAD
                  OUTPUT_VARIABLE STRIDER_IMAGE_COMMITS OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${PROJECT_SOURCE_DIR}" status --porcelain --untracked-files=normal
                  OUTPUT_VARIABLE git_status ERROR_QUIET)
  if(git_status STREQUAL "")
    set(STRIDER_IMAGE_TREE "clean")
  else()
    set(STRIDER_IMAGE_TREE "modified (uncommitted or untracked files at configure time)")
  endif()
endif()
set(STRIDER_IMAGE_VERSION "${PROJECT_VERSION}+${STRIDER_IMAGE_COMMITS}.g${STRIDER_IMAGE_COMMIT}")
if(STRIDER_IMAGE_TREE MATCHES "^modified")
  string(APPEND STRIDER_IMAGE_VERSION ".dirty")
endif()

# ---- CAN bring-up: link settings and the unit's device dependencies from the topology ----
# Without python3-yaml or with a bad topology the tree still configures; only the image cannot be made (below).
set(image_unavailable "")
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import yaml" RESULT_VARIABLE yaml_rc OUTPUT_QUIET ERROR_QUIET)
endif()
if(NOT Python3_Interpreter_FOUND OR NOT yaml_rc EQUAL 0)
  set(image_unavailable "python3 with the yaml module (Debian: python3-yaml) generates the CAN link settings")
  set(can_interfaces "")
  file(WRITE "${image_dir}/can-links.conf" "# not generated: ${image_unavailable}\n")
else()
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" "${deploy_src}/can_links.py" --topology "${STRIDER_IMAGE_TOPOLOGY}"
            --out "${image_dir}/can-links.conf" --restart-ms "${STRIDER_CAN_RESTART_MS}"
            --txqueuelen "${STRIDER_CAN_TXQUEUELEN}" --print-interfaces
    OUTPUT_VARIABLE can_interfaces ERROR_VARIABLE can_error RESULT_VARIABLE can_rc OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT can_rc EQUAL 0)
    set(image_unavailable "cannot generate the CAN link settings from ${STRIDER_IMAGE_TOPOLOGY}: ${can_error}")
    set(can_interfaces "")
  endif()
endif()
set_property(DIRECTORY "${PROJECT_SOURCE_DIR}" APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             "${STRIDER_IMAGE_TOPOLOGY}" "${deploy_src}/can_links.py")
string(REPLACE "\n" ";" can_interfaces "${can_interfaces}")
set(STRIDER_CAN_DEVICE_UNITS "")
foreach(iface IN LISTS can_interfaces)
  string(APPEND STRIDER_CAN_DEVICE_UNITS " sys-subsystem-net-devices-${iface}.device")
endforeach()
string(STRIP "${STRIDER_CAN_DEVICE_UNITS}" STRIDER_CAN_DEVICE_UNITS)
list(JOIN can_interfaces ", " STRIDER_CAN_INTERFACES)
get_filename_component(STRIDER_CAN_TOPOLOGY_NAME "${STRIDER_IMAGE_TOPOLOGY}" NAME)
configure_file("${deploy_src}/strider-can.service.in" "${image_dir}/strider-can.service" @ONLY)
configure_file("${deploy_src}/strider-fw.service.in" "${image_dir}/strider-fw.service" @ONLY)

# ---- install rules (component firmware = the package) ----
if(NOT TARGET strider-fw)
  set(image_unavailable "strider-fw is not built by this tree (firmware/CMakeLists.txt defines no strider-fw target)")
endif()
if(image_unavailable)
  # Configuring still works; `package`/cpack/tools/deploy stop here with the reason.
  string(REPLACE "\"" "'" image_unavailable "${image_unavailable}")
  string(REPLACE "\\" "/" image_unavailable "${image_unavailable}")
  message(STATUS "packaging: no robot image from this tree: ${image_unavailable}")
  install(CODE "message(FATAL_ERROR \"no robot image: ${image_unavailable}\")" COMPONENT firmware)
else()
  install(TARGETS strider-fw RUNTIME DESTINATION bin COMPONENT firmware)
endif()
install(DIRECTORY "${PROJECT_SOURCE_DIR}/firmware/robot" "${PROJECT_SOURCE_DIR}/firmware/params"
                  "${PROJECT_SOURCE_DIR}/firmware/scenarios"
        DESTINATION share/strider COMPONENT firmware)
install(FILES "${image_dir}/can-links.conf" DESTINATION share/strider/can COMPONENT firmware)
install(PROGRAMS "${deploy_src}/strider-can-up" DESTINATION lib/strider COMPONENT firmware)
install(FILES "${image_dir}/strider-can.service" "${image_dir}/strider-fw.service"
        DESTINATION lib/systemd/system COMPONENT firmware)

# ---- manifest: build identity now, file hashes at install time (after RPATH edits, so they match the .deb) ----
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type_upper)
if(NOT STRIDER_TOOLCHAIN_NAME)
  set(STRIDER_TOOLCHAIN_NAME "native")
endif()
get_target_property(warning_flags strider_warnings INTERFACE_COMPILE_OPTIONS)
list(JOIN warning_flags " " warning_flags)
set(header "# Strider robot image manifest: what this image was built from and the SHA-256 of every installed file.
package: strider-fw ${STRIDER_IMAGE_VERSION}
version: ${PROJECT_VERSION}
commit: ${STRIDER_IMAGE_COMMIT}
source_tree: ${STRIDER_IMAGE_TREE}
build_type: ${CMAKE_BUILD_TYPE}
toolchain: ${STRIDER_TOOLCHAIN_NAME} (${CMAKE_SYSTEM_PROCESSOR})
compiler: ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} (${CMAKE_CXX_COMPILER})
cxx_flags: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type_upper}}
warning_flags: ${warning_flags}
linker_flags: ${CMAKE_EXE_LINKER_FLAGS} ${CMAKE_EXE_LINKER_FLAGS_${build_type_upper}}
options: STRIDER_WITH_IPOPT=${STRIDER_WITH_IPOPT} STRIDER_SANITIZE=${STRIDER_SANITIZE} STRIDER_WERROR=${STRIDER_WERROR}
can_topology: ${STRIDER_CAN_TOPOLOGY_NAME}
")
file(WRITE "${image_dir}/manifest-header.txt" "${header}")
install(CODE "set(STRIDER_MANIFEST_HEADER \"${image_dir}/manifest-header.txt\")
set(STRIDER_MANIFEST_DEST \"share/strider/MANIFEST\")
include(\"${PROJECT_SOURCE_DIR}/toolchain/manifest.cmake\")" COMPONENT firmware)

# ---- CPack: one Debian package, strider-fw, from the firmware component ----
set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "strider")
set(CPACK_PACKAGE_VENDOR "Strider")
set(CPACK_PACKAGE_VERSION "${STRIDER_IMAGE_VERSION}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Strider: real-time walking firmware for the DRACO3 humanoid (robot image)")
set(CPACK_PACKAGE_CONTACT "Strider firmware maintainers <strider@localhost>")
set(CPACK_PACKAGE_DIRECTORY "${CMAKE_BINARY_DIR}/packages")
set(CPACK_PACKAGING_INSTALL_PREFIX "${STRIDER_IMAGE_PREFIX}")
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL firmware)
set(CPACK_DEBIAN_FIRMWARE_PACKAGE_NAME "strider-fw")
set(CPACK_DEBIAN_FILE_NAME "DEB-DEFAULT")
set(CPACK_DEBIAN_PACKAGE_SECTION "misc")
set(CPACK_DEBIAN_PACKAGE_PRIORITY "optional")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # dpkg-shlibdeps: Ipopt, yaml-cpp, urdfdom, libstdc++ ... from the binary
set(CPACK_DEBIAN_FIRMWARE_PACKAGE_DEPENDS "iproute2, systemd")  # strider-can-up runs ip; the units
set(CPACK_DEBIAN_FIRMWARE_PACKAGE_CONTROL_EXTRA
    "${deploy_src}/postinst;${deploy_src}/prerm;${deploy_src}/postrm")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
set(CPACK_DEBIAN_COMPRESSION_TYPE "xz")
# Not stripped: the manifest hashes the installed files, and the symbols serve perf on the robot.
set(CPACK_STRIP_FILES OFF)
set(CPACK_SOURCE_GENERATOR "")
include(CPack)
