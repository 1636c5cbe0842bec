# SPDX-License-Identifier: MIT
# Shared vocabulary (header-only). EIGEN_INITIALIZE_MATRICES_BY_ZERO: every default-constructed Eigen object is zero,
# so a message or array of vectors never carries uninitialised memory (the lockstep runs must be bit-reproducible).
# It is set here, on the target every other target links, so all translation units agree (ODR).
strider_add_library(NAME core DEPS Eigen3::Eigen Threads::Threads)
target_compile_definitions(strider_core INTERFACE EIGEN_INITIALIZE_MATRICES_BY_ZERO)
