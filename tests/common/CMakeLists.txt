clasp_test(common_test
  SOURCES checksum_test.cpp binary_io_test.cpp rng_test.cpp heap_test.cpp error_test.cpp json_config_test.cpp
    progress_test.cpp text_test.cpp
  LIBS clasp_common)
