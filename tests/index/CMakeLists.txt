clasp_test(index_flat_test SOURCES flat_index_test.cpp kernels_test.cpp LIBS clasp_index)
clasp_test(index_hnsw_test SOURCES hnsw_index_test.cpp LIBS clasp_index)
clasp_test(index_io_test SOURCES index_io_test.cpp wal_test.cpp factory_test.cpp LIBS clasp_index)
clasp_test(index_rerank_test SOURCES diffusion_test.cpp eval_test.cpp LIBS clasp_index)
