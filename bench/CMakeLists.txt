# Benchmarks print figures; none of them passes or fails on time.
add_executable(bench_ray_rate ray_rate.cpp)
target_link_libraries(bench_ray_rate PRIVATE dermis_render dermis_scene dermis_io embree TBB::tbb)
add_executable(subdiv_bench subdiv_bench.cpp)
target_link_libraries(subdiv_bench PRIVATE dermis_subdiv embree)
add_executable(bench_motion motion_bench.cpp)
target_link_libraries(bench_motion PRIVATE dermis_render dermis_scene dermis_io)
add_executable(bench_bssrdf bssrdf_bench.cpp)
target_link_libraries(bench_bssrdf PRIVATE dermis_render embree)
# The subsurface reference estimator against the probes (scenes shared with tests/render).
add_executable(bench_sss_reference sss_reference_bench.cpp ${CMAKE_SOURCE_DIR}/tests/render/sss_shapes.cpp
                                   ${CMAKE_SOURCE_DIR}/tests/render/test_scenes.cpp)
target_link_libraries(bench_sss_reference PRIVATE dermis_render)
