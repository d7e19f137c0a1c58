# clasp_policy: the closed-loop behaviour generator pi(z, s_t), the done head and rollouts in the simulator.
add_library(clasp_policy STATIC policy.cpp done_head.cpp rollout.cpp noisy_demos.cpp)
target_link_libraries(clasp_policy PUBLIC clasp_models clasp_sim)
