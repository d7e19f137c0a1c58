# Tests mirror index/ (and index/tools/): one file per source file.
clasp_test(index_flat_test SOURCES flat_index_test.cpp kernels_test.cpp row_codec_test.cpp LIBS clasp_index)
clasp_test(index_hnsw_test SOURCES hnsw_index_test.cpp LIBS clasp_index)
clasp_test(index_io_test SOURCES index_io_test.cpp wal_test.cpp durable_index_test.cpp factory_test.cpp LIBS clasp_index)
clasp_test(index_rerank_test SOURCES diffusion_test.cpp eval_test.cpp LIBS clasp_index)
clasp_test(index_core_test SOURCES aligned_buffer_test.cpp gaussian_test.cpp index_test.cpp scoring_test.cpp
  topk_test.cpp vector_store_test.cpp LIBS clasp_index)
clasp_test(index_tools_test SOURCES tools/commands_test.cpp LIBS clasp_index_tools)
