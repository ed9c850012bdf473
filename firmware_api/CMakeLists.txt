# The C API the controller links: drr.h and a thin shim over the core.
add_library(drr STATIC src/drr_api.cpp)
add_library(drr::drr ALIAS drr)
target_include_directories(drr PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(drr PRIVATE drr_core)
target_link_libraries(drr INTERFACE OpenMP::OpenMP_CXX)
target_compile_options(drr PRIVATE -fno-exceptions -fno-rtti)
set_target_properties(drr PROPERTIES POSITION_INDEPENDENT_CODE ON)
