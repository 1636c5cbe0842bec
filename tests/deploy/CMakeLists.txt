# SPDX-License-Identifier: MIT
# Deployment tests (label deploy): the image of this tree deployed to a directory target (files, manifest hashes,
# version, units, rollback), tools/deploy --dry-run and argument errors, and the CAN bring-up chain.
if(CMAKE_CROSSCOMPILING OR STRIDER_CONTROL_ONLY)
  return()
endif()
add_test(NAME deploy_dir_target_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy_dir_target_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
# Exit 77: this tree defines no strider-fw (nothing to package); the test says so.
set_tests_properties(deploy_dir_target_test PROPERTIES LABELS "deploy" TIMEOUT 300 SKIP_RETURN_CODE 77)
add_test(NAME deploy_dry_run_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy_dry_run_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy_dry_run_test PROPERTIES LABELS "deploy;unit" TIMEOUT 60)
add_test(NAME can_bringup_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/can_bringup_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(can_bringup_test PROPERTIES LABELS "deploy;unit" TIMEOUT 60)
