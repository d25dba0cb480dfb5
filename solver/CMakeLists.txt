# dmesh_solver (form factors, backprojection, gathering, reconstruction) lands here.
