# SPDX-License-Identifier: Apache-2.0
# drr-timing's smoke test (tests/CMakeLists.txt): runs it, through the cross-compiling emulator
# when there is one, and checks its exit status and the lines of its report. No timing checks.
#   cmake -DEXE=drr-timing [-DEMULATOR=qemu-aarch64|-L|SYSROOT] -DARGS=--renders|5|... -DEXIT=0|2
#         [-DMETHOD=siddon -DRENDERS=5 -DREGISTRATIONS=1 -DCSV=PATH] -P timing_smoke.cmake
# Lists are separated by "|" (a ";" would split the test's command line).
string(REPLACE "|" ";" emulator "${EMULATOR}")
string(REPLACE "|" ";" args "${ARGS}")
if(CSV)
  file(REMOVE "${CSV}")
endif()
execute_process(COMMAND ${emulator} ${EXE} ${args} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT status STREQUAL "${EXIT}")
  message(FATAL_ERROR "drr-timing ${args}: exit status ${status}, expected ${EXIT}")
endif()
if(EXIT EQUAL 2)
  if(NOT err MATCHES "^drr-timing: [^\n]+\nusage: drr-timing")
    message(FATAL_ERROR "drr-timing ${args}: no reason and usage on stderr")
  endif()
  return()
endif()

string(REPEAT " +[0-9]+\\.[0-9][0-9][0-9]" 7 figures)
if(METHOD STREQUAL "lightfield")
  set(slab "slab bytes: [1-9][0-9]* \\([12] view\\(s\\), [^\n]+\\)\n")
else()
  set(slab "slab bytes: 0\n")
endif()
set(lines
  "^drr-timing, library [0-9]+\n"
  "\nmachine: [^\n]+, [0-9]+ usable CPUs\n"
  "\ndate: [^\n]+\n"
  "\nload average before the run: [^\n]+\n"
  "\nscene: default torso phantom 256x256x256 at 2 mm; [^\n]+\n"
  "\nmethod: ${METHOD}, [12] view\\(s\\)\n"
  "\nthreads: [0-9]+ \\(OMP_WAIT_POLICY [^\n]+\\)\n"
  "\npinning: (off|thread i on usable CPU i [^\n]+|failed: [^\n]+)\n"
  "\ncontext bytes: [1-9][0-9]*\n"
  "\n${slab}"
  "\nlatency in ms, nearest-rank percentiles; jitter = p99.9 - median, spread = max - min\n"
  "\ncall \\(ms\\) +calls +min +median +p99 +p99.9 +max +jitter +spread\n"
  "\nrender ${METHOD} +${RENDERS}${figures}\n")
if(REGISTRATIONS GREATER 0)
  list(APPEND lines "\nregister ${METHOD} +${REGISTRATIONS}${figures}\n"
    "\nregistration: ${REGISTRATIONS} of ${REGISTRATIONS} within 0.5 deg and 0.5 mm of the truth [^\n]+\n")
else()
  list(APPEND lines "\nregistration: skipped\n")
endif()
foreach(line IN LISTS lines)
  if(NOT out MATCHES "${line}")
    message(FATAL_ERROR "drr-timing ${args}: no line matching '${line}'")
  endif()
endforeach()

if(CSV)
  file(STRINGS "${CSV}" rows)
  list(LENGTH rows count)
  math(EXPR expected "1 + ${RENDERS} + ${REGISTRATIONS}")
  list(GET rows 0 header)
  if(NOT count EQUAL expected OR NOT header STREQUAL "call,index,view,ms")
    message(FATAL_ERROR "${CSV}: ${count} lines from '${header}', expected ${expected} from 'call,index,view,ms'")
  endif()
endif()
