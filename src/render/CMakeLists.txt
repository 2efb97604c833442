add_library(dermis_render STATIC camera.cpp film.cpp hit_point.cpp integrator.cpp lights.cpp materials.cpp motion.cpp render_scene.cpp renderer.cpp subsurface.cpp subsurface_reference.cpp)
target_link_libraries(dermis_render PUBLIC dermis_core dermis_geometry dermis_shading dermis_bssrdf dermis_material dermis_subdiv dermis_scene PRIVATE TBB::tbb)
