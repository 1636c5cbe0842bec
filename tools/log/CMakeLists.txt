# SPDX-License-Identifier: MIT
# strider-log: reads the flight log (firmware/loaders/flight_log.hpp) of a run directory, a log root or one file:
# info, csv (log.csv / timing.csv / any stream), cut, events, runs. The Python reader is strider_log.py beside it.
strider_add_executable(NAME strider-log SRCS strider_log_main.cpp DEPS strider::loaders)
