clasp_test(index_flat_test SOURCES flat_index_test.cpp kernels_test.cpp LIBS clasp_index)
