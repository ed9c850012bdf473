# SPDX-License-Identifier: Apache-2.0
# What every build holds: the core's types and statuses, geometry, the volume and its calibration
# curve, view outputs, the planner that sizes and places a context, the render loop, the thread
# team, and the context (its feature parts live in the feature folders beside this one).
# The headers of the feature folders stay in every build: the context and the render loop hold
# their types. Listed here, not globbed, so that a new file is a decision (lib/features.cmake).
set(DRR_COMMON_SOURCES
  drr/common/calibration.cpp
  drr/common/context.cpp
  drr/common/geometry.cpp
  drr/common/planner.cpp
  drr/common/render.cpp
  drr/common/threads.cpp
  drr/common/trig.cpp
  drr/common/view_output.cpp
  drr/common/volume.cpp)
