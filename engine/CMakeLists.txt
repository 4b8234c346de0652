# Dependency order: core <- ecs <- (anim, assets, platform) <- bodytrack <- input <- render <- scene.
add_subdirectory(core)
add_subdirectory(ecs)
add_subdirectory(anim)
add_subdirectory(assets)
add_subdirectory(bodytrack)
add_subdirectory(input)
if(NOT ENGINE_FUZZ)  # the fuzz build needs no window and no GPU
  add_subdirectory(platform)
  add_subdirectory(render)
  add_subdirectory(scene)
endif()
