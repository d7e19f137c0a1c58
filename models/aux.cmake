# The auxiliary heads of CLASP (captioner, behaviour generator, behaviour prior), owned apart
# from the models core. models/CMakeLists.txt includes this file (include(aux.cmake)) after it
# defines clasp_models; each subfolder builds its own library on top of it.
foreach(aux_dir caption prior policy)
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/${aux_dir}/CMakeLists.txt)
    add_subdirectory(${CMAKE_CURRENT_LIST_DIR}/${aux_dir} ${CMAKE_CURRENT_BINARY_DIR}/${aux_dir})
  endif()
endforeach()
