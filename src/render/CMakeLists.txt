add_library(dermis_render STATIC camera.cpp film.cpp hit_point.cpp integrator.cpp light_bvh.cpp light_sampler.cpp lights.cpp materials.cpp motion.cpp render_scene.cpp renderer.cpp scene_lights.cpp spherical_rectangle.cpp subsurface.cpp)
target_link_libraries(dermis_render PUBLIC dermis_core dermis_geometry dermis_shading dermis_bssrdf dermis_material dermis_subdiv dermis_scene PRIVATE TBB::tbb)
