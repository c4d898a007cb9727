# lisse::surfaces: parametric surfaces (B-spline / NURBS, Bézier triangles, callbacks) and their
# tessellation (uniform, adaptive quadtree, adaptive 4-8, triangle grids). Needs curves.
lisse_layer_needs(surfaces curves)
list(APPEND LISSE_CORE_SOURCES
  surfaces/surface.cpp
  surfaces/nurbs_surface.cpp
  surfaces/lattice_mesh.cpp
  surfaces/uniform.cpp
  surfaces/quadtree.cpp
  surfaces/four_eight.cpp
  surfaces/deviation.cpp
)
