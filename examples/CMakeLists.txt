# Example programs built on the dem library; they land in build/bin/.
add_subdirectory(wall_compression)
