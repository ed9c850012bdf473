# Host tools: file formats, phantoms and the command-line programs. They may allocate, do I/O
# and throw; they reach the core only through drr.h.
find_package(TIFF REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)

# --- file formats (host_tools/io) ---
add_subdirectory(io)

# --- phantoms (host_tools/phantom) ---
add_subdirectory(phantom)

# --- programs ---
