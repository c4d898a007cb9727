# lisse::limit — limit points, exact evaluation, tessellation, closest points, face-varying
# evaluation (needs the subdiv layer).
lisse_layer_needs(limit subdiv)
list(APPEND LISSE_CORE_SOURCES
  limit/limit_points.cpp
  limit/evaluate.cpp
  limit/opensubdiv_limit.cpp
  limit/face_varying.cpp
  limit/tessellate.cpp
  limit/triangle_bvh.cpp
  limit/domain_crossing.cpp
  limit/patch_bounds.cpp
  limit/closest_point.cpp
)
