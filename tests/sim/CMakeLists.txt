foreach(part can plant coordinator loop scenarios)
  add_subdirectory(${part})
endforeach()
