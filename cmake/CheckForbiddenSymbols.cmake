# Firmware rule check, run as a script:
#   cmake -DNM=<arm-none-eabi-nm> -DIMAGE_DIR=<dir> [-DEXCLUDE_REGEX=<re>] [-DEXPECT_VIOLATION=ON]
#         -P CheckForbiddenSymbols.cmake
# Checks every *.elf under IMAGE_DIR (recursively) for symbols that mean heap allocation or C++
# exception support was linked in. Fails listing the image and the symbols found. With
# EXPECT_VIOLATION=ON the check is inverted: it fails unless every image has a violation (used
# on a deliberately bad canary image, to show the check detects what it claims to).
cmake_minimum_required(VERSION 3.25)

set(forbidden_regex
  " (malloc|free|calloc|realloc|_malloc_r|_free_r|_calloc_r|_realloc_r|_sbrk|_sbrk_r|memalign|posix_memalign)$"
  " (_Znwj|_Znaj|_ZdlPv|_ZdaPv|_ZdlPvj|_ZdaPvj|_ZnwjRKSt9nothrow_t|_ZnajRKSt9nothrow_t|_ZnwjSt11align_val_t)$"
  " (__cxa_allocate_exception|__cxa_throw|__cxa_begin_catch|__cxa_end_catch|__cxa_rethrow|__gxx_personality_v0|_Unwind_RaiseException|_Unwind_Resume)$"
)

file(GLOB_RECURSE images "${IMAGE_DIR}/*.elf")
set(checked 0)
set(violations "")
foreach(image IN LISTS images)
  if(DEFINED EXCLUDE_REGEX AND image MATCHES "${EXCLUDE_REGEX}")
    continue()
  endif()
  # -u: undefined references too (a reference alone means the image would need the symbol).
  execute_process(COMMAND ${NM} ${image} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} failed on ${image}")
  endif()
  string(REPLACE "\n" ";" lines "${symbols}")
  set(found "")
  foreach(line IN LISTS lines)
    foreach(re IN LISTS forbidden_regex)
      if(line MATCHES "${re}")
        list(APPEND found "${CMAKE_MATCH_1}")
      endif()
    endforeach()
  endforeach()
  math(EXPR checked "${checked} + 1")
  if(found)
    list(REMOVE_DUPLICATES found)
    list(JOIN found ", " found_text)
    message("${image}: links ${found_text}")
    list(APPEND violations "${image}")
  else()
    message("${image}: no heap, no exception support")
  endif()
endforeach()

if(checked EQUAL 0)
  message(FATAL_ERROR "no firmware image (*.elf) found under ${IMAGE_DIR}: nothing was checked")
endif()
list(LENGTH violations n_bad)
if(EXPECT_VIOLATION)
  if(NOT n_bad EQUAL checked)
    message(FATAL_ERROR "expected every image to violate the rule, but ${n_bad} of ${checked} did")
  endif()
  message("check detected the violation in ${n_bad} canary image(s), as it must")
elseif(n_bad GREATER 0)
  message(FATAL_ERROR "${n_bad} of ${checked} firmware image(s) link heap or exception support")
else()
  message("${checked} firmware image(s) checked: none links heap or exception support")
endif()
