clasp_test(server_validate_test SOURCES validate_test.cpp LIBS clasp_server)
clasp_test(server_service_test SOURCES service_test.cpp LIBS clasp_engine_doubles)
clasp_test(server_work_queue_test SOURCES work_queue_test.cpp LIBS clasp_server)
clasp_test(server_config_test SOURCES config_test.cpp LIBS clasp_server)
clasp_test(server_index_store_test SOURCES index_store_test.cpp LIBS clasp_engine_doubles)
clasp_test(server_engine_factory_test SOURCES engine_factory_test.cpp LIBS clasp_server)
# The real model adapter with the shipped captioning heads (deploy/data/clasp-default.model).
clasp_test(server_clasp_model_adapter_test SOURCES clasp_model_adapter_test.cpp LIBS clasp_server)
if(TARGET clasp_client)
  clasp_test(server_dds_server_test SOURCES dds_server_test.cpp LIBS clasp_engine_doubles clasp_client)
  # run_daemon in a child process on loopback, talked to through the client.
  clasp_test(server_daemon_test SOURCES daemon_test.cpp LIBS clasp_server clasp_client)
endif()
