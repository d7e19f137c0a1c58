clasp_test(client_test SOURCES client_test.cpp LIBS clasp_client)
