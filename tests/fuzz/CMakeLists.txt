# Fuzz targets. Each is built with the ordinary compiler as a replay test (every file of its
# corpus, tests/fuzz/corpus/<name>/: the seeds and every crash ever found, run on every build),
# and with DRR_BUILD_FUZZERS (clang; toolchain/fuzz.sh) as a libFuzzer binary fuzz_<name>.
option(DRR_BUILD_FUZZERS "Build the libFuzzer targets (clang, with -fsanitize=fuzzer-no-link in CMAKE_CXX_FLAGS)" OFF)
set(fuzz_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

function(drr_fuzz_target name source)
  add_executable(replay_${name} ${source} replay_main.cpp)
  target_link_libraries(replay_${name} PRIVATE ${ARGN})
  add_test(NAME fuzz_replay_${name} COMMAND replay_${name} ${fuzz_corpus}/${name})
  if(DRR_BUILD_FUZZERS)
    add_executable(fuzz_${name} ${source})
    target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

drr_fuzz_target(render fuzz_render.cpp drr::drr)
drr_fuzz_target(slab fuzz_slab.cpp drr::drr)
if(DRR_BUILD_HOST_TOOLS)
  drr_fuzz_target(metaimage fuzz_metaimage.cpp drr_io drr::drr)
  drr_fuzz_target(scene fuzz_scene.cpp drr_tool_common)
endif()
