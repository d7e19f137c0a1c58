# Index benchmarks: index_bench (Google Benchmark suite over clasp_index) and index_compare (the
# side-by-side program against FAISS and hnswlib, built only when both Debian packages are found).
if(NOT TARGET clasp_index)
  return()
endif()

add_executable(index_bench ${CMAKE_CURRENT_LIST_DIR}/index_bench.cpp)
target_link_libraries(index_bench PRIVATE clasp_index benchmark::benchmark)

find_path(FAISS_INCLUDE_DIR faiss/IndexFlat.h)
find_library(FAISS_LIBRARY NAMES libfaiss.a faiss)
find_path(HNSWLIB_INCLUDE_DIR hnswlib/hnswlib.h)
find_package(BLAS)
find_package(LAPACK)
if(FAISS_INCLUDE_DIR AND FAISS_LIBRARY AND HNSWLIB_INCLUDE_DIR AND BLAS_FOUND AND LAPACK_FOUND)
  # Debian's libfaiss is a static archive calling sgemm_ through libblas.so.3 and using OpenMP.
  add_executable(index_compare ${CMAKE_CURRENT_LIST_DIR}/index_compare.cpp)
  target_include_directories(index_compare SYSTEM PRIVATE ${FAISS_INCLUDE_DIR} ${HNSWLIB_INCLUDE_DIR})
  target_link_libraries(index_compare PRIVATE clasp_index ${FAISS_LIBRARY} ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES}
                        OpenMP::OpenMP_CXX CLI11::CLI11 benchmark::benchmark)
else()
  message(STATUS "index_compare: FAISS/hnswlib/BLAS not found, comparison benchmark not built")
endif()
