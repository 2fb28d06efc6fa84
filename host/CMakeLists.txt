# Host side: the coordinator's libraries and programs (Linux, ordinary modern C++).
# Libraries first, then the programs that link them.

add_subdirectory(apps)
