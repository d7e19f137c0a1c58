# Real daemons (the clasp-server binary) and clients over DDS on loopback, with the shipped model.
if(TARGET clasp-server AND TARGET clasp_client)
  clasp_test(e2e_daemon_test SOURCES daemon_test.cpp LIBS clasp_server clasp_client LABEL e2e TIMEOUT 600)
  add_dependencies(e2e_daemon_test clasp-server)
endif()
if(TARGET clasp AND TARGET clasp-server)
  clasp_test(e2e_cli_test SOURCES cli_test.cpp LIBS clasp_sim nlohmann_json::nlohmann_json LABEL e2e TIMEOUT 300)
  add_dependencies(e2e_cli_test clasp clasp-server)
endif()
