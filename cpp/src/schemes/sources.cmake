# lisse::schemes (Doo-Sabin, sqrt3, 4-8, butterfly, midpoint, Warren Loop; curve schemes; the
# icosphere).
list(APPEND LISSE_CORE_SOURCES
  schemes/topo.cpp
  schemes/doo_sabin.cpp
  schemes/sqrt3.cpp
  schemes/triangle_split.cpp
  schemes/four_eight.cpp
  schemes/schemes.cpp
  schemes/curve_schemes.cpp
  schemes/icosphere.cpp
)
