# Dependency order: core <- ecs <- (anim, assets, input, platform) <- render.
add_subdirectory(core)
add_subdirectory(ecs)
add_subdirectory(anim)
add_subdirectory(assets)
