# Real daemons (the clasp-server binary) and clients over DDS on loopback.
if(TARGET clasp-server AND TARGET clasp_client AND TARGET clasp_index)
  clasp_test(e2e_daemon_test SOURCES daemon_test.cpp LIBS clasp_server clasp_client LABEL e2e TIMEOUT 600)
  add_dependencies(e2e_daemon_test clasp-server)
  # The caption path with the real model and heads (models/caption built).
  if(TARGET clasp_heads AND TARGET clasp_models)
    target_compile_definitions(e2e_daemon_test PRIVATE CLASP_E2E_CAPTION=1)
  endif()
endif()
if(TARGET clasp AND TARGET clasp-server AND TARGET clasp_index)
  clasp_test(e2e_cli_test SOURCES cli_test.cpp LIBS clasp_sim nlohmann_json::nlohmann_json LABEL e2e TIMEOUT 300)
  add_dependencies(e2e_cli_test clasp clasp-server)
endif()
