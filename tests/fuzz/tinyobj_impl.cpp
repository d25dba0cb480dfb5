// tinyobjloader's implementation, compiled into the fuzz targets (double build, as
// tinyobjloader::tinyobjloader_double) so that the sanitizers see inside LoadMtl too.
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
