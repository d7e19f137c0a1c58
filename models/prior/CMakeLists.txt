# clasp_prior: the conditional RealNVP behaviour prior (z | s_0).
add_library(clasp_prior STATIC real_nvp.cpp)
target_link_libraries(clasp_prior PUBLIC clasp_models)
