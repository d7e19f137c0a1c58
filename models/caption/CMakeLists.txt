# clasp_caption: the frozen causal LM, the CLIPCap-style mapper, beam search / greedy decoding and
# the captioner built from them.
add_library(clasp_caption STATIC beam_search.cpp causal_lm.cpp mapper.cpp captioner.cpp)
target_link_libraries(clasp_caption PUBLIC clasp_models clasp_sim)
