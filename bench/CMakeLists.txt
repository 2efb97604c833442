# Benchmarks print figures; none of them passes or fails on time.
add_executable(bench_ray_rate ray_rate.cpp)
target_link_libraries(bench_ray_rate PRIVATE dermis_render dermis_scene dermis_io embree TBB::tbb)
add_executable(subdiv_bench subdiv_bench.cpp)
target_link_libraries(subdiv_bench PRIVATE dermis_subdiv embree)
add_executable(bench_motion motion_bench.cpp)
target_link_libraries(bench_motion PRIVATE dermis_render dermis_scene dermis_io)
add_executable(bench_bssrdf bssrdf_bench.cpp)
target_link_libraries(bench_bssrdf PRIVATE dermis_render embree)
add_executable(bench_texture texture_bench.cpp)
target_link_libraries(bench_texture PRIVATE dermis_render dermis_scene dermis_io OpenImageIO::OpenImageIO)
add_executable(bench_farm farm_bench.cpp)
target_link_libraries(bench_farm PRIVATE dermis_render dermis_scene dermis_io)
add_executable(bench_lights lights_bench.cpp)
target_link_libraries(bench_lights PRIVATE dermis_render dermis_scene dermis_io)
# Cycles comparison (bench/cycles/run.py): image statistics of the renders.
add_executable(bench_image_stats cycles/image_stats.cpp)
target_link_libraries(bench_image_stats PRIVATE OpenImageIO::OpenImageIO)
# Variance decomposition of the subsurface estimator on a shot (e.g. bench/cycles' head).
add_executable(bench_sss_variance sss_variance.cpp)
target_link_libraries(bench_sss_variance PRIVATE dermis_render dermis_scene dermis_io TBB::tbb)
# The subsurface reference estimator against the probes (scenes shared with tests/render).
add_executable(bench_sss_reference sss_reference_bench.cpp ${CMAKE_SOURCE_DIR}/tests/render/sss_shapes.cpp
                                   ${CMAKE_SOURCE_DIR}/tests/render/test_scenes.cpp)
target_link_libraries(bench_sss_reference PRIVATE dermis_render)
