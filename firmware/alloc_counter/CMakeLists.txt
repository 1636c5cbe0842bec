# SPDX-License-Identifier: MIT
# Heap-allocation counter (operator new / malloc interposition, per thread): the proof behind "the RT loop allocates
# nothing", used by the firmware runtime and the no_alloc tests alike. std only.
strider_add_library(NAME alloc_counter SRCS alloc_counter.cpp)
