find_package(GTest REQUIRED)
include(GoogleTest)

add_library(manylight_test_support STATIC test_support.cpp scene_builder.cpp)
target_link_libraries(manylight_test_support PUBLIC manylight_core GTest::gtest)
target_compile_definitions(manylight_test_support PUBLIC
  MANYLIGHT_BINARY="$<TARGET_FILE:manylight>"
  MANYLIGHT_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")

# Every GPU test pins lavapipe and runs under the Khronos validation layer (test_support.cpp fails a
# test on any validation error). The pipeline cache lives in the build tree.
set(TEST_ENVIRONMENT
  "VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json"
  "MANYLIGHT_CACHE_DIR=${CMAKE_BINARY_DIR}/pipeline-cache")

foreach(name bvh gltf brdf path_tracer vpl compensation compare cli correctness limits methods golden shader_source stages mrcs vsl watch plan auto progressive layers environment materials encodings glass crop lightcuts emitter_tree)
  add_executable(${name}_test ${name}_test.cpp)
  target_link_libraries(${name}_test PRIVATE manylight_test_support GTest::gtest_main)
  target_compile_options(${name}_test PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
  gtest_discover_tests(${name}_test PROPERTIES ENVIRONMENT "${TEST_ENVIRONMENT}" TIMEOUT 900
                       DISCOVERY_TIMEOUT 60)
endforeach()
add_dependencies(cli_test manylight)
add_dependencies(watch_test manylight)

# The farm scripts (tools/slurm) on a one-node Slurm cluster the test starts and stops itself; needs
# root (slurmd) and Debian's slurm-wlm and munge (tools/install-deps.sh).
add_test(NAME Slurm.OneNodeClusterRendersTilesAndSeedsAndSurvivesFaults
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/slurm_cluster_test.sh $<TARGET_FILE:manylight>)
set_tests_properties(Slurm.OneNodeClusterRendersTilesAndSeedsAndSurvivesFaults PROPERTIES
                     ENVIRONMENT "${TEST_ENVIRONMENT}" TIMEOUT 300 SKIP_RETURN_CODE 77)
