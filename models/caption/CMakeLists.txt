# clasp_caption: beam search / greedy decoding, the frozen causal LM, the CLIPCap-style mapper and
# the captioner built from them. Links the models core (layers, losses).
if(TARGET clasp_caption)
  return()
endif()
add_library(clasp_caption STATIC
  beam_search.cpp
  causal_lm.cpp
  mapper.cpp
  captioner.cpp
)
target_link_libraries(clasp_caption PUBLIC clasp_models clasp_sim)
