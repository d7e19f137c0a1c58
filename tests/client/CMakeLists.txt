clasp_test(client_test SOURCES client_test.cpp LIBS clasp_client)
# Against an in-process daemon on loopback (tests/support/loopback_daemon.h).
clasp_test(client_eval_test SOURCES eval_test.cpp LIBS clasp_client clasp_engine_doubles)
if(TARGET clasp_cli)
  clasp_test(client_dataset_test SOURCES dataset_test.cpp LIBS clasp_cli)
  clasp_test(client_commands_test SOURCES commands_test.cpp LIBS clasp_cli clasp_engine_doubles)
endif()
