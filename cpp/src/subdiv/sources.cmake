# lisse::subdiv — our own subdivision kernels, the OpenSubdiv backend, face-varying refinement.
list(APPEND LISSE_CORE_SOURCES
  subdiv/options.cpp
  subdiv/opensubdiv_backend.cpp
  backend/opensubdiv_refiner.cpp
  subdiv/topology.cpp
  subdiv/region.cpp
  subdiv/rules.cpp
  subdiv/refine.cpp
  subdiv/interpolate.cpp
  subdiv/plan.cpp
  subdiv/subdivide.cpp
  subdiv/face_varying.cpp
)
