# Tests of host tools and programs that need no hardware: the daemon's parts (tests/tools/daemon).
add_subdirectory(daemon)
