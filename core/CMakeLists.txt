# What every stage shares: errors, the plain Scene and Mesh types, vector maths, boxes and the
# BVH, the RNG, tolerances, atomic file writing, text-file reading. Plain C++, no dependencies.
dmesh_room(dmesh_core text_file.cpp)
