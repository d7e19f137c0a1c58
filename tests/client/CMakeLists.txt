clasp_test(client_test SOURCES client_test.cpp LIBS clasp_client)
clasp_test(client_participant_test SOURCES participant_test.cpp LIBS clasp_wire)
