# The exact discontinuity mesher. CGAL stays inside these translation units: the only public
# header is include/mesher/mesher.h (plain types); kernel.h and the CDT types are internal.
dmesh_room(dmesh_mesher
  exact_scene.cpp
  critical_curves.cpp
  contacts.cpp
  visibility_clipping.cpp
  event_context.cpp
  eee_curves.cpp
  receiver_mesh.cpp
  mesher.cpp
  lazy_once.cpp
  exact_constructions.cpp
)
target_link_libraries(dmesh_mesher PUBLIC dmesh_core PRIVATE CGAL::CGAL TBB::tbb)
# CGAL's lazy numbers call pthread_once once per node they evaluate exactly; lazy_once.cpp has
# one without glibc's system call per call. Every executable that links the mesher takes it
# (--undefined pulls it from the archive even when no object before the mesher refers to it).
target_link_options(dmesh_mesher INTERFACE "LINKER:--wrap=pthread_once"
                    "LINKER:--undefined=__wrap_pthread_once")
# The allocator of the top-level CMakeLists (tcmalloc when installed), for every executable that
# links the mesher.
if(DMESH_MALLOC_LIBRARY)
  target_link_libraries(dmesh_mesher INTERFACE ${DMESH_MALLOC_LIBRARY})
endif()
