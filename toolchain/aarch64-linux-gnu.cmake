# SPDX-License-Identifier: MIT
# Cross toolchain: Debian's g++-aarch64-linux-gnu against an arm64 sysroot unpacked from Debian .debs
# (toolchain/sysroot/fetch-sysroot; DESIGN §8: Ipopt, ODE and yaml-cpp are not Multi-Arch: same). Tests run under
# qemu-aarch64-static with the sysroot as its -L prefix.
#   cmake -S . -B build-aarch64 --toolchain toolchain/aarch64-linux-gnu.cmake -DSTRIDER_SYSROOT=DIR -DSTRIDER_CONTROL_ONLY=ON
# STRIDER_SYSROOT defaults to <build dir>/sysroot (the CMakePresets.json layout).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(STRIDER_TOOLCHAIN_NAME "aarch64-linux-gnu" CACHE INTERNAL "toolchain recorded in the image manifest")
set(STRIDER_TARGET_TRIPLE aarch64-linux-gnu)

if(NOT STRIDER_SYSROOT)
  if(DEFINED ENV{STRIDER_SYSROOT})
    set(STRIDER_SYSROOT "$ENV{STRIDER_SYSROOT}" CACHE PATH "arm64 sysroot (toolchain/sysroot/fetch-sysroot)")
  else()
    set(STRIDER_SYSROOT "${CMAKE_BINARY_DIR}/sysroot" CACHE PATH "arm64 sysroot (toolchain/sysroot/fetch-sysroot)")
  endif()
endif()
# try_compile projects re-read this file: hand them the same sysroot.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES STRIDER_SYSROOT)
if(NOT EXISTS "${STRIDER_SYSROOT}/usr/include/eigen3")
  message(FATAL_ERROR "aarch64 toolchain: no arm64 sysroot at STRIDER_SYSROOT='${STRIDER_SYSROOT}'. Create it with\n"
                      "  toolchain/sysroot/fetch-sysroot --sysroot ${STRIDER_SYSROOT}")
endif()
set(CMAKE_SYSROOT "${STRIDER_SYSROOT}")

find_program(STRIDER_CROSS_CXX ${STRIDER_TARGET_TRIPLE}-g++)
find_program(STRIDER_CROSS_CC ${STRIDER_TARGET_TRIPLE}-gcc)
if(NOT STRIDER_CROSS_CXX OR NOT STRIDER_CROSS_CC)
  message(FATAL_ERROR "aarch64 toolchain: ${STRIDER_TARGET_TRIPLE}-g++/-gcc not found (apt-get install g++-aarch64-linux-gnu)")
endif()
set(CMAKE_C_COMPILER "${STRIDER_CROSS_CC}")
set(CMAKE_CXX_COMPILER "${STRIDER_CROSS_CXX}")

# Headers, libraries and package files only from the sysroot; programs (pkg-config, qemu) from the host.
set(CMAKE_FIND_ROOT_PATH "${STRIDER_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Ipopt's .pc is in /usr/lib/pkgconfig (coinor-libipopt-dev is not multiarch), the rest in the multiarch dir.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${STRIDER_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
    "${STRIDER_SYSROOT}/usr/lib/${STRIDER_TARGET_TRIPLE}/pkgconfig:${STRIDER_SYSROOT}/usr/lib/pkgconfig:${STRIDER_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")
# The linker follows the DT_NEEDED of Ipopt/MUMPS (in /usr/lib and /usr/lib/<triple>) inside the sysroot.
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "-Wl,-rpath-link,${STRIDER_SYSROOT}/usr/lib/${STRIDER_TARGET_TRIPLE}:${STRIDER_SYSROOT}/lib/${STRIDER_TARGET_TRIPLE}:${STRIDER_SYSROOT}/usr/lib")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "${CMAKE_EXE_LINKER_FLAGS_INIT}")

# add_test() commands run through qemu-user with the sysroot as the loader prefix.
find_program(STRIDER_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64)
if(STRIDER_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${STRIDER_QEMU_AARCH64};-L;${STRIDER_SYSROOT}")
endif()
