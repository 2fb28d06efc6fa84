foreach(part can plant loop scenarios)
  add_subdirectory(${part})
endforeach()
