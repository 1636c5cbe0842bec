# SPDX-License-Identifier: MIT
# Stand-alone build of the libFuzzer targets with clang (the main build may use GCC): the frame decoder (codec +
# backend receive path), the topology parser and, for the operator link ([ops]), the command and obstacle verifiers
# and strider-ctl's handling of the robot's messages, with AddressSanitizer and UndefinedBehaviorSanitizer.
cmake_minimum_required(VERSION 3.22)
project(strider_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
get_filename_component(SRC ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
set(SAN -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1)
set(COMMON ${SRC}/hal/socketcan/codec.cpp ${SRC}/hal/socketcan/topology.cpp ${SRC}/hal/socketcan/transport.cpp
           ${SRC}/hal/socketcan/socketcan_joint_bus.cpp ${SRC}/hal/udp_obstacles/udp_obstacle_source.cpp
           ${SRC}/firmware/loaders/can_topology_file.cpp ${SRC}/firmware/loaders/yaml_fields.cpp)
foreach(t fuzz_frame_decoder fuzz_topology_parser)
  add_executable(${t} ${SRC}/tests/fuzz/${t}.cpp ${COMMON})
  target_include_directories(${t} PRIVATE ${SRC})
  target_compile_options(${t} PRIVATE ${SAN})
  target_link_options(${t} PRIVATE ${SAN})
  target_compile_definitions(${t} PRIVATE STRIDER_SOURCE_DIR="${SRC}")
  target_link_libraries(${t} PRIVATE Eigen3::Eigen yaml-cpp)
endforeach()
# The frame harness loads the URDF once (limits for the start-up checks).
target_sources(fuzz_frame_decoder PRIVATE ${SRC}/firmware/loaders/urdf_loader.cpp)
target_link_libraries(fuzz_frame_decoder PRIVATE PkgConfig::URDFDOM)

# [logs] The flight log reader (pure std + zlib).
find_package(ZLIB REQUIRED)
add_executable(fuzz_flight_log ${SRC}/tests/fuzz/fuzz_flight_log.cpp ${SRC}/firmware/loaders/flight_log.cpp)
target_include_directories(fuzz_flight_log PRIVATE ${SRC})
target_compile_options(fuzz_flight_log PRIVATE ${SAN})
target_link_options(fuzz_flight_log PRIVATE ${SAN})
target_compile_definitions(fuzz_flight_log PRIVATE STRIDER_HAVE_ZLIB=1)
target_link_libraries(fuzz_flight_log PRIVATE ZLIB::ZLIB)

# [ops] The operator link: the lcm-gen'd types, the protocol, the obstacle source, strider-ctl's views.
find_program(LCM_GEN lcm-gen REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
file(GLOB lcm_files ${SRC}/hal/lcm/messages/*.lcm)
set(lcm_headers)
foreach(m command_t obstacle_t obstacles_t footstep_t telemetry_t event_t)
  list(APPEND lcm_headers ${CMAKE_CURRENT_BINARY_DIR}/gen/strider_lcm/${m}.hpp)
endforeach()
add_custom_command(OUTPUT ${lcm_headers}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${CMAKE_CURRENT_BINARY_DIR}/gen ${lcm_files}
  DEPENDS ${lcm_files} VERBATIM)
add_custom_target(lcm_types DEPENDS ${lcm_headers})
set(OPS_COMMON ${SRC}/hal/lcm/protocol.cpp ${SRC}/hal/lcm/lcm_obstacle_source.cpp ${SRC}/tools/ctl/ctl_view.cpp)
foreach(t fuzz_command_verifier fuzz_obstacle_verifier fuzz_robot_messages fuzz_seed_writer)
  add_executable(${t} ${SRC}/tests/fuzz/${t}.cpp ${OPS_COMMON})
  add_dependencies(${t} lcm_types)
  target_include_directories(${t} PRIVATE ${SRC})
  target_include_directories(${t} SYSTEM PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen)
  target_link_libraries(${t} PRIVATE Eigen3::Eigen PkgConfig::SODIUM)
  if(NOT t STREQUAL fuzz_seed_writer)  # the seed writer is an ordinary program
    target_compile_options(${t} PRIVATE ${SAN})
    target_link_options(${t} PRIVATE ${SAN})
  endif()
endforeach()
