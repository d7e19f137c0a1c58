# Tests mirror idl/: the API <-> wire conversion and the loopback participant.
clasp_test(idl_convert_test SOURCES convert_test.cpp LIBS clasp_wire)
clasp_test(idl_participant_test SOURCES participant_test.cpp LIBS clasp_wire)
