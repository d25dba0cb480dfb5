# dmesh_viewer (Embree camera rays, OpenImageIO output, overlays) lands here.
