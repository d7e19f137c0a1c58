# Shared test helpers. clasp_gradcheck: the finite-difference checker every models test uses.
if(TARGET clasp_models AND NOT TARGET clasp_gradcheck)
  add_library(clasp_gradcheck STATIC gradcheck.cpp)
  target_link_libraries(clasp_gradcheck PUBLIC clasp_models)
endif()
