# Benchmarks (Google Benchmark). Figures go to docs/BENCHMARKS.md with the command that made them.
add_executable(bench_ecs ecs_view_bench.cpp)
target_link_libraries(bench_ecs PRIVATE engine::ecs benchmark::benchmark)
engine_set_warnings(bench_ecs)

add_executable(bench_bvh bvh_parse_bench.cpp)
target_link_libraries(bench_bvh PRIVATE engine::assets benchmark::benchmark)
engine_set_warnings(bench_bvh)

add_executable(bench_motion_search motion_search_bench.cpp)
target_link_libraries(bench_motion_search PRIVATE motion_search::motion_search)
engine_set_warnings(bench_motion_search)

add_executable(bench_render render_bench.cpp)
target_link_libraries(bench_render PRIVATE engine::render)
engine_set_warnings(bench_render)

# Retargeting quality per character (foot slide, bone directions): a deterministic table, no timing
add_executable(bench_retarget_quality retarget_quality.cpp)
target_link_libraries(bench_retarget_quality PRIVATE engine::scene engine::assets fmt::fmt)
engine_set_warnings(bench_retarget_quality)

# The depth body tracker's frame rate on one core (timing)
add_executable(bench_bodytrack bodytrack_bench.cpp)
target_link_libraries(bench_bodytrack PRIVATE engine::scene engine::bodytrack engine::assets benchmark::benchmark)
engine_set_warnings(bench_bodytrack)
