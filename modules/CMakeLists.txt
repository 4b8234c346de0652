# Modules plug into the engine through one install call; the engine never includes them.
add_subdirectory(motion_search)
