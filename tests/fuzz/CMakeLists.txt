# SPDX-License-Identifier: Apache-2.0
# Fuzz targets. Each is built with the ordinary compiler as a replay test (every file of its
# corpus, tests/fuzz/corpus/<name>/: the seeds, a minimised copy of the fuzzing work corpus and
# every crash ever found, run on every build), and with DRR_BUILD_FUZZERS (clang; toolchain/fuzz.sh)
# as a libFuzzer binary fuzz_<name>. EXPECT names the kinds of accepted calls the corpus must
# reach (replay_main.cpp, --expect-accepted): the checks on accepted calls must run every time.
option(DRR_BUILD_FUZZERS "Build the libFuzzer targets (clang, with -fsanitize=fuzzer-no-link in CMAKE_CXX_FLAGS)" OFF)
set(fuzz_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

function(drr_fuzz_target name source)
  cmake_parse_arguments(PARSE_ARGV 2 fuzz "" "" "LIBS;EXPECT")
  list(TRANSFORM fuzz_EXPECT PREPEND "--expect-accepted=")
  add_executable(replay_${name} ${source} replay_main.cpp)
  target_link_libraries(replay_${name} PRIVATE ${fuzz_LIBS})
  add_test(NAME fuzz_replay_${name} COMMAND replay_${name} --expect-accepted ${fuzz_EXPECT} ${fuzz_corpus}/${name})
  if(DRR_BUILD_FUZZERS)
    add_executable(fuzz_${name} ${source})
    target_link_libraries(fuzz_${name} PRIVATE ${fuzz_LIBS})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

# The render corpus was grown on full builds, whose configurations take any feature bits: a build
# without Siddon or trilinear refuses most of its inputs (checked as refusals) and need reach only
# some accepted render; the slab target needs Siddon to build slabs.
if(DRR_WITH_SIDDON AND DRR_WITH_TRILINEAR)
  drr_fuzz_target(render fuzz_render.cpp LIBS drr::drr
    EXPECT "render siddon raw" "render siddon gantry" "render trilinear raw" "render trilinear gantry")
elseif(DRR_WITH_SIDDON OR DRR_WITH_TRILINEAR)
  drr_fuzz_target(render fuzz_render.cpp LIBS drr::drr)
endif()
if(DRR_WITH_SIDDON AND DRR_WITH_LIGHTFIELD)
  drr_fuzz_target(slab fuzz_slab.cpp LIBS drr::drr EXPECT "slab attach")
endif()
if(DRR_BUILD_HOST_TOOLS)
  drr_fuzz_target(metaimage fuzz_metaimage.cpp LIBS drr_io drr::drr EXPECT "metaimage i16 volume" "metaimage f32 volume")
  drr_fuzz_target(scene fuzz_scene.cpp LIBS drr_tool_common EXPECT "scene")
endif()
